/* pamctl_drive.h - pamctl acting as a controller: it holds a current valve
 * command and hands out PlantStates one period at a time, in both server
 * modes. In sim mode (real time) it streams the current command at
 * PAMCTL_STREAM_HZ (the watchdog expects a live controller) and returns each
 * PlantState as it arrives; in lockstep mode it writes the command and a
 * StepRequest of one period, and returns the state that step produced, so a
 * run is reproducible bit for bit.
 */
#ifndef PAMCTL_DRIVE_H
#define PAMCTL_DRIVE_H

#include <stdbool.h>
#include <stdint.h>

#include "pamctl_session.h"

/* 200 Hz: every 5 ms, well within the 10 ms deadline the writer offers. */
#define PAMCTL_STREAM_HZ 200.0

struct pamctl_drive {
	struct pamctl_session *s;
	bool lockstep;
	double rate_hz;         /* the server's period rate */
	pamhil_ValveCommand cmd; /* the current command; seq of its newest write */
	bool cmd_changed;       /* not yet written */
	uint64_t cmd_first_seq; /* seq of the first write of the current command */
	int64_t last_write_ns;
	uint64_t commands_sent;
	uint64_t steps;
	bool have_last;
	pamhil_PlantState last; /* the newest state handed out */
	uint64_t states_missing; /* sim: seq gaps; lockstep: steps whose state was lost */
};

/* Wait for the server (mode and rate from its ServerStatus), create what the
 * drive needs and wait until the server's readers match. Exit code. */
int pamctl_drive_start(struct pamctl_drive *d, struct pamctl_session *s);
/* Make (mode, u) the current command. Sim: written at once. */
int pamctl_drive_set_valve(struct pamctl_drive *d, int32_t mode, double u);
/* True once st shows the current command applied (its mode, and a
 * last_valve_seq at or after the command's first write). */
bool pamctl_drive_applied(const struct pamctl_drive *d, const pamhil_PlantState *st);
/* The next PlantState (exit code; PAMCTL_EXIT_NO_SERVER after one line if
 * the server stops answering within --timeout). */
int pamctl_drive_next(struct pamctl_drive *d, pamhil_PlantState *out);
/* A ServerCommand, waited for until acknowledged. Exit code. */
int pamctl_drive_server_command(struct pamctl_drive *d, int32_t kind, const char *arg);
/* A Disturbance (rig_id, seq and source time filled in), acknowledged. */
int pamctl_drive_disturb(struct pamctl_drive *d, pamhil_Disturbance *dist);
/* Reset the plant and bring it to rest under HOLD with the safety layer
 * NORMAL (resetting the safety latch if needed): the start of a scenario.
 * *rest receives the last state at rest. Exit code. */
int pamctl_drive_reset_to_rest(struct pamctl_drive *d, pamhil_PlantState *rest);

#endif /* PAMCTL_DRIVE_H */
