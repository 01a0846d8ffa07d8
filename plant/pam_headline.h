/* pam_headline.h - the headline figures of docs/model.md ("Definitions of
 * the headline figures"), computed incrementally from a trace: feed the
 * command times (fill, exhaust, separation) and one sample (t, X_M, X_M')
 * at a time. Allocation-free and I/O-free except the JSON writers, so the
 * offline pamsim and a live client (pamctl, from PlantState samples)
 * compute the same numbers.
 *
 *   max_arm_position_m      max X_M   over fill <= t <= end of lift
 *   max_arm_velocity_m_s    max X_M'  over the same window
 *   lift_time_s             from fill until X_M stays within 2 % of its value
 *                           at the end of the lift (the exhaust command)
 *   lower_time_s            from exhaust until X_M is back at 0
 *   peak_arm_velocity_after_separation_m_s   max X_M' for t > separation
 * The end of the lift is the exhaust command, or the separation if that
 * comes first. Commands must be registered no later than the first sample
 * after them. A figure that is not defined (no exhaust, ...) is NAN / null. */
#ifndef PAM_HEADLINE_H
#define PAM_HEADLINE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "pam_presets.h"
#include "pam_statics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Lift samples kept for the settling time; beyond it the record is thinned
 * by 2 (stride doubles): exact up to 8192 samples per lift (8 s at 1 kHz). */
#define PAM_HEADLINE_CAPACITY 8192

enum pam_headline_command {
	PAM_HL_FILL = 0,
	PAM_HL_EXHAUST = 1,
	PAM_HL_SEPARATION = 2,
};

struct pam_headline_cfg {
	double settle_band; /* 0.02: the 2 % band of lift_time_s */
	double zero_tol_m;  /* X_M <= this is "back at 0" (1e-6 m) */
};

struct pam_headline {
	struct pam_headline_cfg cfg;
	double t_fill, t_exhaust, t_separation; /* NAN until commanded */
	double max_pos, max_vel;
	double peak_after_sep;
	double lower_time;
	double last_t, last_x, last_v; /* previous sample */
	double lift_last_t, lift_last_x; /* latest sample of the lift window */
	bool have_last, have_lift;
	uint64_t samples;
	int n, stride, skip;
	double buf_t[PAM_HEADLINE_CAPACITY];
	double buf_x[PAM_HEADLINE_CAPACITY];
};

struct pam_headline_figures {
	double max_arm_position_m;
	double max_arm_velocity_m_s;
	double lift_time_s;
	double lower_time_s;
	double peak_arm_velocity_after_separation_m_s;
};

void pam_headline_cfg_default(struct pam_headline_cfg *out);
void pam_headline_init(struct pam_headline *h, const struct pam_headline_cfg *cfg);
void pam_headline_command(struct pam_headline *h, enum pam_headline_command c, double t_s);
void pam_headline_sample(struct pam_headline *h, double t_s, double X_m, double Xdot_m_s);
void pam_headline_figures(const struct pam_headline *h, struct pam_headline_figures *out);

/* The five keys above as JSON members ("key": value, ...) without braces, so
 * a caller can add its own; and as one object followed by a newline. */
void pam_headline_write_json_members(FILE *out, const struct pam_headline_figures *f);
void pam_headline_write_json(FILE *out, const struct pam_headline_figures *f);

/* Operator-force correctable ranges, one member per figure:
 *   "fig8_correctable_range_mm":   {"L0_1.5_m": [lo, hi], "L0_2.0_m": ..., "L0_3.0_m": ...}
 *   "fig9_correctable_range_pct":  {"p_0.2_MPa": [lo, hi], ...}
 *   "fig10_correctable_range_pct": {"m_100_kg": [lo, hi], ...}
 * lo, hi: the position error dx (mm, or % of L0) at Q = -50 N and +50 N. */
void pam_headline_write_opforce_json(FILE *out, const struct pam_opforce_case *cases,
				     const struct pam_opforce_result *res, int n);

#ifdef __cplusplus
}
#endif
#endif /* PAM_HEADLINE_H */
