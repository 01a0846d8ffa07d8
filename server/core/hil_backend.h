/* hil_backend.h - what differs between the modes, as one ops table per mode,
 * chosen once at start-up (hil_core_init, from the config's mode; LinuxCNC's
 * one RtapiApp chosen in makeApp, ros2_control's SystemInterface read/write):
 * where a period's measurement comes from, where its applied inputs go, which
 * clock the watchdog reads and what the mode allows or needs. The period
 * (hil_core.c) and the daemon call the table; neither tests the mode.
 *
 *   sim       the model is the machine, free-running on the wall clock
 *   lockstep  the model is the machine, one period per StepRequest: every
 *             figure in plant time, so that a run is reproducible
 *   rig       a physical rig over CANopen; the model runs beside it as its
 *             twin (the residual watches the rig against it); its table is
 *             in server/rig/, which only the daemon links: the core's own
 *             tables are sim and lockstep, a program adds others through
 *             hil_core_config.backends
 *
 * A backend keeps its own state behind backend.state (NULL for the model's);
 * the period hands it nothing of its own: read() stores what the hardware
 * says in that state, measure() and safety_inputs() take it from there.
 *
 * Per period, in this order: read() (RT thread, before the period: the
 * hardware's newest state), then inside hil_core_period() measure(),
 * command_age_s(), safety_inputs(), the plant step, measure_after_step();
 * then write() (RT thread, the applied inputs to the actuators). Every op of
 * a period is RT-SAFE: no allocation, no lock, no blocking call.
 */
#ifndef HIL_BACKEND_H
#define HIL_BACKEND_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pam_plant.h"
#include "pam_safety.h"

struct hil_core;
struct hil_period_in;

/* what the sensors say at a period's start (and, sim, at its end) */
struct hil_measurement {
	double x_m, v_m_s, a_m_s2, p_Pa;
	bool accel_valid;    /* false: the safety layer differentiates v itself */
	bool measured;       /* a machine's sensors read it (not the model's state) */
};

/* counters of the hardware side, read after each read() */
struct hil_backend_status {
	uint64_t frames_rejected;   /* malformed and unexpected frames so far */
};

struct hil_backend {
	const struct hil_backend_ops *ops;
	void *state;                  /* the backend's own (NULL: none); open sets it, close frees it */
};

struct hil_backend_ops {
	const char *name;             /* "sim", "lockstep", "rig" (= the config's mode) */
	int mode;                     /* the enum hil_mode it serves */
	/* what the mode allows */
	bool steps_on_request;        /* one period per StepRequest (lockstep) */
	bool plant_resettable;        /* ServerCommand PLANT_RESET honoured */
	uint32_t faults_possible;     /* bit (1 << hil_fault_kind) a Disturbance may inject */
	/* what the mode needs and what it gives */
	bool needs_security;          /* moves a machine: refuses to run without DDS Security
				       * unless [dds] insecure = true (then says so loudly) */
	bool has_can_bus;             /* its hardware is a CAN bus ([can], --can) */
	bool measures_sensors;        /* its samples are a machine's measurement, with the
				       * residual against the model beside it */
	/* life cycle, outside the loop. open: NULL if there is nothing to open;
	 * else 0 with msg saying what was opened, or -1 with msg naming the
	 * cause; hw_config is the backend's own configuration (rig: struct
	 * pam_can_config). close after open, whatever it returned (and without
	 * one). open_phase names it in the start-up's phase line. */
	const char *open_phase;
	int (*open)(struct hil_backend *b, const void *hw_config, char *msg, size_t msglen);
	void (*close)(struct hil_backend *b);
	/* hardware I/O of a period (the RT thread, around hil_core_period) */
	void (*read)(struct hil_backend *b, int64_t now_ns, struct hil_backend_status *st);
	void (*write)(struct hil_backend *b, const struct pam_inputs *applied, int64_t now_ns);
	/* inside hil_core_period */
	void (*measure)(struct hil_core *c, const struct hil_period_in *in, struct hil_measurement *m);
	void (*measure_after_step)(struct hil_core *c, struct hil_measurement *m);
	/* the watchdog's age of the newest command, < 0 before the first */
	double (*command_age_s)(const struct hil_core *c, int64_t now_ns);
	/* the mode's part of the monitors' inputs: their time base, the DDS
	 * deadline, the twin residual, the bus's state (the rest is common,
	 * hil_core.c) */
	void (*safety_inputs)(const struct hil_core *c, const struct hil_period_in *in,
			      const struct hil_measurement *m, struct pam_safety_inputs *si);
};

extern const struct hil_backend_ops hil_backend_sim;
extern const struct hil_backend_ops hil_backend_lockstep;

/* the table of a mode (enum hil_mode): the core's own (sim, lockstep), else
 * the first of extra (NULL-terminated, or NULL) whose mode it is; NULL for
 * an unknown one */
const struct hil_backend_ops *hil_backend_for_mode(int mode, const struct hil_backend_ops *const *extra);

/* Pieces a backend's ops may use (backend_model.c). */
/* the model's state through the sensor faults (bias, stuck, noise): what the
 * sensors of a simulated machine read; measured false */
void hil_measure_model(const struct hil_core *c, struct hil_measurement *m);
/* the watchdog's age on the wall clock, without the server's own stalls */
double hil_command_age_wall_s(const struct hil_core *c, int64_t now_ns);
/* the DDS deadline as the monitors take it on the wall clock */
bool hil_deadline_missed_wall(const struct hil_core *c, const struct hil_period_in *in,
			      double command_age_s);

#endif /* HIL_BACKEND_H */
