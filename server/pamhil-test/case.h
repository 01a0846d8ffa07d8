/* case.h - one controller test case as pamhil-test runs it: the data model
 * that the case-file parser (case_yaml.c) fills, the sweep expands
 * (case_sweep.c), the runner executes (run_case.c), the expectations judge
 * (expect.c) and the reports print (report_*.c). docs/testing.md is the
 * file format and the exact meaning of every field.
 *
 * Units are SI (plant time in s, positions in m, forces in N, pressures in
 * Pa inside; MPa gauge only where a key's name says so). Strings are owned
 * by the case (heap, freed by case_free); arrays are heap with a count.
 */
#ifndef PAMHIL_TEST_CASE_H
#define PAMHIL_TEST_CASE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define CASE_NAME_MAX 128

/* A `KEY: value` pair passed through to pamhild's config, in a section. */
struct case_kv {
	char *key;   /* e.g. "m_M", "watchdog_timeout_s" */
	char *value; /* as text, validated by pamhild itself (and checked by name here) */
	int line, column; /* where it was written, for messages */
};

/* One segment of a profile (reference position or operator force). A
 * profile is a list of segments sorted by `at`; each holds from its `at`
 * to the next one's `at` (the last to the end of the run). */
enum profile_kind {
	PROFILE_HOLD,  /* value */
	PROFILE_RAMP,  /* from the profile's value at `at` to `to` over `duration_s`, then holds `to` */
	PROFILE_SINE,  /* offset + amplitude sin(2 pi frequency (t - at) + phase) */
	PROFILE_TABLE, /* piecewise linear through (t_s[i], v[i]), t absolute plant time; holds the ends */
};

struct profile_segment {
	enum profile_kind kind;
	double at_s;
	double value;          /* HOLD */
	double to, duration_s; /* RAMP */
	double offset, amplitude, frequency_hz, phase_rad; /* SINE */
	size_t n_points;       /* TABLE */
	double *t_s, *v;
};

struct profile {
	size_t n;
	struct profile_segment *seg; /* sorted by at_s */
};

/* One scheduled Disturbance (kinds as idl/pamhil.idl FAULT_*). */
struct case_fault {
	int32_t kind;    /* pamhil_FAULT_* */
	int32_t channel; /* pamhil_SENSOR_* (sensor faults) */
	double at_s;     /* plant time */
	double value;    /* SI: kg, m, Pa, m^2, or sigma (m, Pa) for sensor_noise */
	int line, column;
};

enum expect_kind {
	EXPECT_SETTLE,       /* |signal - value| <= tolerance for every t in [by, end] */
	EXPECT_OVERSHOOT,    /* max excursion beyond target, away from the start, <= max */
	EXPECT_RMS_ERROR,    /* RMS of (reference - signal) over [from, to] <= max */
	EXPECT_NEVER,        /* signal never > above / < below / |.| > abs_above in [from, to] */
	EXPECT_TRIP,         /* a trip of `cause` within within_ms of fault[fault_index] applying */
	EXPECT_NO_TRIP,      /* no trip in [from, to] */
	EXPECT_NO_REJECTED,  /* ServerStatus.rejected[] all 0 (unknown_rig excepted) at the end */
	EXPECT_WATCHDOG,     /* trip cause watchdog within the watchdog timeout (+ slack_ms) of the last applied command after the controller stops */
	EXPECT_VALUE,        /* signal at time `at` in [min, max] */
	EXPECT_PEAK,         /* max of signal (or |signal| if abs) over [from, to] in [min, max] */
	EXPECT_KIND_COUNT,
};

struct expectation {
	enum expect_kind kind;
	char *name;          /* the verdict's name; default "<kind>" or "<kind>#i" if repeated */
	char *signal;        /* a recording column, or reference_position_m, tracking_error_m */
	double value, tolerance, by_s;      /* SETTLE */
	double target;                      /* OVERSHOOT (NAN: the reference's value at the end) */
	double max, min;                    /* OVERSHOOT, RMS_ERROR, VALUE, PEAK (NAN: unbounded) */
	double from_s, to_s;                /* windows (NAN: start / end of the run) */
	double above, below, abs_above;     /* NEVER (NAN: not checked) */
	int32_t cause;                      /* TRIP: pamhil_CAUSE_* */
	int fault_index;                    /* TRIP: index into faults[] (-1: the first fault) */
	double within_ms;                   /* TRIP */
	double slack_ms;                    /* WATCHDOG: beyond the timeout (default: one period) */
	double at_s;                        /* VALUE */
	bool abs;                           /* PEAK */
	int line, column;
};

enum case_mode { CASE_MODE_LOCKSTEP, CASE_MODE_SIM };

struct case_controller {
	bool attach;       /* true: a controller already running; the runner starts nothing */
	char *command;     /* with {rig_id} {domain} {rate} {duration} {seed} {out} placeholders */
	double rate_hz;    /* what {rate} becomes (default: the server's rate) */
	double stop_at_s;  /* plant time at which the runner SIGKILLs it; NAN: never */
};

struct case_sweep_axis {
	char *param;       /* a [plant] name */
	size_t n;          /* grid: the values */
	double *values;
	double lo, hi;     /* random: uniform in [lo, hi] */
};

enum sweep_kind { SWEEP_NONE, SWEEP_GRID, SWEEP_RANDOM };

struct case_sweep {
	enum sweep_kind kind;
	size_t n_axes;
	struct case_sweep_axis *axes;
	unsigned draws;    /* random */
};

struct test_case {
	char *file;        /* the case file it came from */
	char *suite;       /* JUnit testsuite: `suite:` or the file's stem */
	char *name;        /* `name:` or the file's stem; a sweep draw appends "[m_M=12,h=900]" */
	uint64_t seed;     /* sweep draws and sensor noise */
	double duration_s; /* plant time */
	double timeout_s;  /* wall-clock bound of the whole case (error beyond it) */
	enum case_mode mode;
	double rate_hz;
	size_t n_plant, n_safety, n_server;
	struct case_kv *plant;   /* [plant] keys */
	struct case_kv *safety;  /* [safety] keys */
	struct case_kv *server;  /* further [server] keys (e.g. state_decimation) */
	double initial_x_m, initial_pressure_MPa_gauge; /* NAN: pamhild's default (rest) */
	struct case_controller controller;
	struct profile reference;
	bool reference_velocity;  /* publish the profile's derivative as feed-forward */
	struct profile operator_force;
	size_t n_faults;
	struct case_fault *faults; /* sorted by at_s */
	struct case_sweep sweep;   /* SWEEP_NONE after expansion */
	size_t n_expect;
	struct expectation *expect;
};

/* The verdict of one expectation. */
enum verdict_status { VERDICT_PASS, VERDICT_FAIL, VERDICT_ERROR };

struct verdict {
	char name[CASE_NAME_MAX];
	enum expect_kind kind;
	enum verdict_status status;
	double measured;      /* NAN when there is none */
	double bound;         /* the bound it was held to (NAN: none) */
	double first_fail_s;  /* first plant time it failed; NAN if it passed or is not time-local */
	char message[256];    /* one line: what was expected, what was measured */
};

struct case_result {
	char suite[CASE_NAME_MAX], name[CASE_NAME_MAX], file[512];
	enum verdict_status status; /* FAIL if any verdict failed, ERROR if the case could not run */
	char error[512];            /* ERROR: why */
	double wall_s, plant_s;     /* the run's wall-clock and plant time */
	uint64_t seed;
	size_t n_params;            /* the sweep draw's parameters (for the report) */
	char param_name[16][32];
	double param_value[16];
	char recording[1024], server_log[1024], controller_log[1024], plot[1024]; /* "" if none */
	size_t n_verdicts;
	struct verdict *verdicts;
};

const char *expect_kind_name(enum expect_kind k);  /* "settle", "overshoot", ... (the YAML key) */
const char *verdict_status_name(enum verdict_status s); /* "pass", "fail", "error" */

void case_free(struct test_case *c);
void case_result_free(struct case_result *r);

#endif /* PAMHIL_TEST_CASE_H */
