/* emu_faults.h - pamrig-emu's fault injection commands: the text form used on
 * the command line (--fault T:KIND[:ARGS]) and on stdin (one per line, with
 * or without a time), parsed and validated here. The plant faults mirror the
 * Disturbance kinds of idl/pamhil.idl; the CAN faults exist only on the bus.
 */
#ifndef PAM_EMU_FAULTS_H
#define PAM_EMU_FAULTS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

enum pam_emu_fault_kind {
	/* plant and sensors (Disturbance FAULT_*) */
	PAM_EMU_VALVE_STUCK = 0,     /* valve frozen in the mode it has now */
	PAM_EMU_SENSOR_BIAS,         /* channel reading += value (Pa or m of the sensor) */
	PAM_EMU_SENSOR_STUCK,        /* channel frozen at its current reading */
	PAM_EMU_LEAK,                /* leak orifice area [m^2] */
	PAM_EMU_LOAD,                /* load mass -> value [kg] */
	PAM_EMU_LOAD_SEPARATION,     /* load mass -> 0 */
	PAM_EMU_CLEAR,               /* clear sensor, valve, leak and CAN faults */
	/* CANopen node and bus */
	PAM_EMU_HEARTBEAT_STOP,
	PAM_EMU_HEARTBEAT_RESUME,
	PAM_EMU_PDO_STOP,            /* no TPDOs (node stays operational) */
	PAM_EMU_PDO_RESUME,
	PAM_EMU_BUS_OFF,             /* error frame BUSOFF, silence, RESTARTED after value s */
	PAM_EMU_ERROR_PASSIVE,       /* CRTL error passive, back to active after value s */
	PAM_EMU_ERROR_BURST,         /* value bus-error frames with rising error counters */
	PAM_EMU_LINK_DOWN,           /* interface down for value s (ENETDOWN everywhere) */
	PAM_EMU_RESET,               /* node reboots: boot-up, pre-operational */
	PAM_EMU_PREOP,               /* node falls back to pre-operational by itself */
	PAM_EMU_EMCY,                /* send EMCY with code value */
	PAM_EMU_GARBAGE,             /* one each: unknown id, short, out-of-range, bad state, RTR */
	PAM_EMU_QUIT,
	PAM_EMU_FAULT_COUNT,
};

enum pam_emu_channel { PAM_EMU_CH_PRESSURE = 0, PAM_EMU_CH_POSITION = 1 };

struct pam_emu_fault {
	bool timed;     /* "T:..." given; else at once */
	double t_s;     /* time on the fault clock (plant time by default) */
	int kind;       /* enum pam_emu_fault_kind */
	int channel;    /* sensor faults */
	double value;   /* bias, area, kg, duration s, count, EMCY code */
};

/* Parse "[T:]KIND[:ARG[:ARG]]", e.g. "3.0:heartbeat-stop",
 * "sensor-bias:pressure:20000", "1.5:bus-off:0.3". 0, or -1 with one line
 * naming the bad part in msg. Leading/trailing blanks are ignored. */
int pam_emu_fault_parse(const char *text, struct pam_emu_fault *out, char *msg, size_t msglen);
const char *pam_emu_fault_name(int kind);
/* The fault list with arguments and defaults (for --help). */
void pam_emu_fault_describe(FILE *out);

#ifdef __cplusplus
}
#endif
#endif /* PAM_EMU_FAULTS_H */
