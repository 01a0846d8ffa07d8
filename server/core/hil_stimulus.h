/* hil_stimulus.h - a stimulus profile over plant time (pamhild --stimulus):
 * the reference X_M [m] (optionally with a velocity feed-forward [m/s]) and
 * an operator force [N], each a column of rows at non-decreasing times.
 *
 * The value at plant time t: before the first row, no reference and no
 * force; between two rows, linear in t; a repeated time is a step (the
 * later row holds from then on); after the last row, the last row holds.
 * A row counts from the first query whose t is within slack_s of its time
 * (the caller's rounding of plant time, a sum of periods: hil_core passes
 * half a period, as for a fault's at_time_s).
 *
 * The table is the caller's (pamhild's loader allocates it before the
 * loop); the lookup only reads it and moves a cursor: allocation-free and
 * O(1) amortised for non-decreasing times, a rescan from the first row when
 * time goes back (a plant reset).
 */
#ifndef HIL_STIMULUS_H
#define HIL_STIMULUS_H

#include <stdbool.h>
#include <stddef.h>

struct hil_stimulus {
	size_t n;                   /* rows, >= 1 */
	const double *t_s;          /* plant time of each row, non-decreasing */
	const double *position_m;   /* reference X_M; NULL: no reference column */
	const double *velocity_m_s; /* reference X_M'; NULL: none (needs position_m) */
	const double *force_N;      /* operator force Q; NULL: none */
};

struct hil_stimulus_cursor {
	size_t begun;       /* rows with t_s <= threshold */
	double threshold_s; /* t + slack of the last query */
};

struct hil_stimulus_value {
	bool has_reference;  /* a reference column and t at or after its first row */
	bool has_velocity;
	double position_m, velocity_m_s;
	double force_N;      /* 0 before the first row or without the column */
};

void hil_stimulus_cursor_init(struct hil_stimulus_cursor *c);
/* The value at t_s (see above). RT-SAFE. */
void hil_stimulus_at(const struct hil_stimulus *s, struct hil_stimulus_cursor *c, double t_s,
		     double slack_s, struct hil_stimulus_value *out);

#endif /* HIL_STIMULUS_H */
