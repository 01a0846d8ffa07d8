/* pamhil_client.h - the loop every example controller shares, on
 * libpamhil-client (<pamhil/client.h>, docs/client.md) with the types of
 * idl/pamhil.idl, as a controller outside this repository would be:
 *  - sim mode (pamhild free-running in real time): wait for each PlantState,
 *    run the control law at the controller's rate on the newest state and
 *    write a ValveCommand;
 *  - lockstep mode: run the control law, write the ValveCommand and a
 *    StepRequest for the periods until the next control instant (naming the
 *    command's seq, so the server applies it first), wait for the PlantState
 *    it produced (or its StepReply). The run is then reproducible. The loop
 *    runs on Cyclone's receive thread (pamhil_client_run_lockstep), so
 *    `control` and `observe` are called there, one call at a time: no
 *    thread is woken between a step's PlantState and the next StepRequest.
 * The server's mode and rate come from its ServerStatus. A Reference the
 * server publishes (pamhild --stimulus) is handed to the control law with
 * the state it holds for; in lockstep, when ServerStatus.reference_replayed,
 * a step counts as done only once its state's Reference is in too, so that
 * two runs see the same reference at the same period.
 */
#ifndef PAMHIL_CLIENT_H
#define PAMHIL_CLIENT_H

#include <stdbool.h>
#include <stdint.h>

#include "pamhil_reference.h"
#include "pamhil_steptime.h"
#include "pamhil_topics.h"

#define PAMHIL_EXIT_OK 0
#define PAMHIL_EXIT_NO_SERVER 1
#define PAMHIL_EXIT_USAGE 2

struct pamhil_client_opts {
	uint32_t rig_id;    /* pamhild's default is 1 */
	uint32_t domain;
	double rate_hz;     /* control rate, [100, 10000]: the ValveCommand deadline is 10 ms */
	double duration_s;  /* plant time to run */
	double timeout_s;   /* discovery, and the longest silence of the server */
	bool reset_plant;   /* start with ServerCommand PLANT_RESET (also resets safety) */
	int priority;       /* SCHED_FIFO priority of the controller, 0: normal scheduling */
	const char *security; /* --security DIR/NAME: DDS Security identity (pamhil-keys), NULL: none */
};

struct pamhil_controller {
	void *ctx;
	/* The command for the newest state; dt_s: plant time since the last call
	 * (0 on the first). ref: the server's Reference that holds for this
	 * command (pamhil_reference.h), NULL when there is none (the
	 * controller's own set point). mode: VALVE_*; u for VALVE_PROPORTIONAL. */
	void (*control)(void *ctx, const pamhil_PlantState *st, const pamhil_Reference *ref,
			double dt_s, int32_t *mode, double *u);
	/* Every state received, in order (statistics), with the Reference that
	 * holds for it (or NULL); may be NULL. */
	void (*observe)(void *ctx, const pamhil_PlantState *st, const pamhil_Reference *ref);
};

struct pamhil_client_result {
	int32_t server_mode;      /* MODE_* */
	double server_rate_hz;
	uint64_t commands_sent;
	uint64_t steps;           /* lockstep StepRequests */
	uint64_t states;          /* PlantStates received */
	uint64_t states_missing;  /* seq gaps */
	uint64_t tripped_states;  /* states with the safety layer tripped */
	int32_t last_cause;       /* CAUSE_* of the last tripped state */
	pamhil_PlantState last;   /* the final state */
	/* lockstep, the control loop's steps: StepRequest written -> its
	 * StepReply and its last PlantState in hand */
	struct pamhil_steptime_summary step_rtt;
	double loop_wall_s;       /* wall time of the control loop */
	double loop_plant_s;      /* plant time it covered (its periods / the server's rate) */
};

/* Run the controller for opts->duration_s of plant time. Returns an exit
 * code (PAMHIL_EXIT_NO_SERVER after one line on stderr when no server
 * answers within opts->timeout_s). */
int pamhil_client_run(const struct pamhil_client_opts *opts, const struct pamhil_controller *ctl,
		      struct pamhil_client_result *res);

/* Parse the options every example takes (--rig-id --domain --rate
 * --duration --timeout --priority --reset); argv[i] is consumed if it is one of them.
 * Returns 1 if consumed (i advanced past its value), 0 if not ours, -1 on a
 * bad value (one line printed). */
int pamhil_client_parse_opt(struct pamhil_client_opts *opts, int argc, char **argv, int *i);
void pamhil_client_opts_default(struct pamhil_client_opts *opts);
/* A finite number in [lo, hi], or -1 with one line on stderr naming it. */
int pamhil_parse_number(const char *prog, const char *name, const char *text, double lo,
			double hi, double *out);

#endif /* PAMHIL_CLIENT_H */
