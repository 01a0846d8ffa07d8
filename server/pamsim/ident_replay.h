/* ident_replay.h - a recording's applied inputs replayed through
 * libpamplant's step at the recording's own time steps, from its first
 * state (pamsim identify, ident.h). */
#ifndef PAMSIM_IDENT_REPLAY_H
#define PAMSIM_IDENT_REPLAY_H

#include <stdbool.h>
#include <stddef.h>

#include "pam_plant.h"
#include "recin.h"

/* Replay r with p into xs, ps (gauge), r->n each; sigma_x, sigma_p decide
 * whether the first state is on a stop. False with msg when the plant could
 * not be made; a failed step holds the last state for the rest (step_failed,
 * msg naming the row). */
bool ident_replay(const struct recin *r, const struct pam_params *p, double sigma_x,
		  double sigma_p, double *xs, double *ps, bool *step_failed, char *msg, size_t len);

/* whether row i is compared at a measurement lag of lag periods: not the
 * first lag + 1 rows, not a row with a sensor bias or a stuck sensor (its
 * reading is not the plant's) */
bool ident_row_used(const struct recin *r, size_t i, int lag);

#endif /* PAMSIM_IDENT_REPLAY_H */
