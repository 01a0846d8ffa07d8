/* hil_backend.h - what differs between the modes, as one ops table per mode,
 * chosen once at start-up (hil_core_init, from the config's mode; LinuxCNC's
 * one RtapiApp chosen in makeApp, ros2_control's SystemInterface read/write):
 * where a period's measurement comes from, where its applied inputs go, which
 * clock the watchdog reads and what the mode allows. The period (hil_core.c)
 * and the daemon call the table; neither tests the mode.
 *
 *   sim       the model is the machine, free-running on the wall clock
 *   lockstep  the model is the machine, one period per StepRequest: every
 *             figure in plant time, so that a run is reproducible
 *   rig       a physical rig over CANopen; the model runs beside it as its
 *             twin (the residual watches the rig against it)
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
struct hil_period_out;
struct hil_rig_inputs;
struct pam_can_config;
struct pam_rig_master;

/* what the sensors say at a period's start (and, sim, at its end) */
struct hil_measurement {
	double x_m, v_m_s, a_m_s2, p_Pa;
	bool accel_valid;    /* false: the safety layer differentiates v itself */
};

/* counters of the hardware side, read after each read() */
struct hil_backend_status {
	uint64_t frames_rejected;   /* malformed and unexpected frames so far */
};

struct hil_backend {
	const struct hil_backend_ops *ops;
	struct pam_rig_master *rig;   /* rig: the CANopen master, RT thread only after start */
	uint64_t rig_samples_seen;    /* rig: TPDO2 samples already handed to the core */
};

struct hil_backend_ops {
	const char *name;             /* "sim", "lockstep", "rig" (= the config's mode) */
	/* what the mode allows */
	bool steps_on_request;        /* one period per StepRequest (lockstep) */
	bool plant_resettable;        /* ServerCommand PLANT_RESET honoured */
	uint32_t faults_possible;     /* bit (1 << hil_fault_kind) a Disturbance may inject */
	/* life cycle, outside the loop. open: NULL if there is nothing to open;
	 * else 0 with msg saying what was opened, or -1 with msg naming the
	 * cause. open_phase names it in the start-up's phase line. */
	const char *open_phase;
	int (*open)(struct hil_backend *b, const struct pam_can_config *can, char *msg,
		    size_t msglen);
	void (*close)(struct hil_backend *b);
	/* hardware I/O of a period (the RT thread, around hil_core_period) */
	void (*read)(struct hil_backend *b, int64_t now_ns, struct hil_rig_inputs *in,
		     struct hil_backend_status *st);
	void (*write)(struct hil_backend *b, const struct pam_inputs *applied, int64_t now_ns);
	/* inside hil_core_period */
	void (*measure)(struct hil_core *c, const struct hil_period_in *in, struct hil_measurement *m);
	void (*measure_after_step)(struct hil_core *c, struct hil_measurement *m);
	/* the watchdog's age of the newest command, < 0 before the first */
	double (*command_age_s)(const struct hil_core *c, int64_t now_ns);
	/* the mode's part of the monitors' inputs: their time base, the DDS
	 * deadline, the twin residual (the rest is common, hil_core.c) */
	void (*safety_inputs)(const struct hil_core *c, const struct hil_period_in *in,
			      const struct hil_measurement *m, struct pam_safety_inputs *si);
};

extern const struct hil_backend_ops hil_backend_sim;
extern const struct hil_backend_ops hil_backend_lockstep;
extern const struct hil_backend_ops hil_backend_rig;

/* the table of a mode (enum hil_mode), NULL for an unknown one */
const struct hil_backend_ops *hil_backend_for_mode(int mode);

#endif /* HIL_BACKEND_H */
