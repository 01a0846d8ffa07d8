/* pamhil_track.h - what the example controllers report at the end: the
 * position error against the set point, or against the server's Reference
 * where one held, over the run (final error, RMS and worst error over the
 * last window, first time within a tolerance, overshoot), printed as text
 * or as one JSON object.
 */
#ifndef PAMHIL_TRACK_H
#define PAMHIL_TRACK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "pamhil_client.h"

#define PAMHIL_TRACK_CAPACITY 32768 /* > 1 s at 10 kHz */

struct pamhil_track {
	double setpoint_m;
	double tol_m;          /* "reached": |error| <= tol */
	bool started;
	double t0_s;           /* plant time of the first sample */
	double x0_m;
	double reach_time_s;   /* from t0; NAN until reached */
	double x_min_m, x_max_m;
	double last_t_s, last_x_m;
	double last_target_m;  /* the set point or the Reference of the newest sample */
	size_t reference_samples; /* samples whose error is against a Reference */
	size_t head, count;
	double t_s[PAMHIL_TRACK_CAPACITY];
	double e_m[PAMHIL_TRACK_CAPACITY];
};

struct pamhil_track_summary {
	double final_position_m;
	double final_error_m;        /* set point (or Reference) - X_M at the end */
	double final_target_m;       /* that set point or Reference */
	double rms_error_window_m;   /* over the last window_s */
	double max_abs_error_window_m;
	double reach_time_s;
	double overshoot_m;          /* beyond the final target, away from the start */
	double run_time_s;
	size_t window_samples;
};

void pamhil_track_init(struct pamhil_track *t, double setpoint_m, double tol_m);
void pamhil_track_add(struct pamhil_track *t, double t_s, double x_m);
/* A sample against a Reference (ref non-NULL) or the set point (NULL). */
void pamhil_track_add_ref(struct pamhil_track *t, double t_s, double x_m,
			  const pamhil_Reference *ref);
void pamhil_track_summarize(const struct pamhil_track *t, double window_s,
			    struct pamhil_track_summary *out);
/* Text lines, or one JSON object with the client result beside it. */
void pamhil_track_print(FILE *f, const char *controller, const struct pamhil_track *t,
			const struct pamhil_track_summary *s, const struct pamhil_client_result *r,
			bool json);

#endif /* PAMHIL_TRACK_H */
