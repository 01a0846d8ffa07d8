/* server_config.h - libpamconfig: the schema of pamhild's whole configuration
 * as data, and the struct it fills. Every key of every section ([server] [rt]
 * [dds] [log] here; [plant], [safety], [can] from the tables beside libpamplant,
 * libpamsafety and libpamcan) with its type, bound, default, unit and meaning;
 * one call lists, looks up, validates or applies any of them. pamhild's
 * config.c, `pamhild --describe-config`, pamhil-test's case check and the
 * docs' key table all read it, so none keeps a copy of a key or a bound.
 *
 * Errors: 0, or -1 with a message in the caller's buffer naming the section,
 * the key and its bound ("[server] rate_hz = 20000: must be a number in
 * [100, 10000] Hz"). No I/O, no printing. Start-up code: the listing and
 * the checks keep static defaults and scratch, so they are not for two
 * threads at once.
 */
#ifndef SERVER_CONFIG_H
#define SERVER_CONFIG_H

#include <limits.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "can_config.h"
#include "hil_core.h"
#include "pam_plant.h"
#include "pam_safety.h"

enum overrun_policy {
	OVERRUN_SKIP = 0,     /* drop the missed periods: the plant falls behind wall time */
	OVERRUN_CATCH_UP = 1, /* run them back to back: plant time keeps wall time */
};

/* lockstep: which thread runs a StepRequest's periods */
enum lockstep_thread {
	LOCKSTEP_THREAD_DDS = 0, /* the one that received the request: no hand-off (comms.c) */
	LOCKSTEP_THREAD_RT = 1,  /* the RT thread, as in sim mode */
};

struct server_config {
	/* [server] */
	enum hil_mode mode;
	double rate_hz;
	uint32_t rig_id;
	double duration_s;            /* 0: until SIGINT/SIGTERM */
	enum overrun_policy overrun;
	double status_hz;
	uint32_t state_decimation;    /* publish every Nth PlantState */
	double command_max_age_s;     /* 0: off (clocks of other machines differ) */
	double operator_force_max_N;
	bool damper_always_on;        /* comparison runs: eq. (9) damper in every period */
	char stimulus_path[PATH_MAX]; /* CSV of the reference / force profile, '' = none */
	uint64_t seed;                /* FAULT_SENSOR_NOISE draws, [0, 2^63) */
	double initial_x_m;           /* the plant's start and reset state */
	double initial_pressure_MPa_gauge;
	/* [rt] */
	int priority;                 /* SCHED_FIFO 1..99 */
	int cpu;                      /* RT thread core, -1: not pinned */
	int comms_cpu;                /* comms and publisher threads, -1: not pinned */
	int comms_priority;           /* their SCHED_FIFO priority, 0: SCHED_OTHER */
	bool require_rt;
	bool lock_memory;
	uint32_t warmup_periods;
	enum lockstep_thread lockstep_thread;
	/* [dds] */
	uint32_t domain;
	char security[PATH_MAX];      /* DDS Security identity DIR/NAME, '' = none */
	bool insecure;                /* rig mode may run without it (loudly) */
	/* [log] */
	char record_path[PATH_MAX];   /* CSV, or MCAP for a name ending in .mcap */
	int verbosity;                /* 0 quiet, 1 info, 2 debug */
	double blackbox_s;            /* seconds kept before a trip, 0: no black box */
	double blackbox_after_s;      /* seconds after a trip in its file */
	char record_dir[PATH_MAX];    /* where the black-box files go */
	/* [plant] */
	struct pam_params params;
	/* [safety] */
	bool safety_enabled;
	struct pam_safety_config safety;
	/* [can]: rig mode (server/can, docs/can.md) */
	struct pam_can_config can;
};

enum pam_config_type {
	PAM_CONFIG_NUMBER,  /* a finite decimal number in [min, max] */
	PAM_CONFIG_INTEGER, /* a whole number in [min, max] */
	PAM_CONFIG_BOOL,    /* true|false (also yes|no, on|off, 1|0) */
	PAM_CONFIG_ENUM,    /* one of names */
	PAM_CONFIG_STRING,  /* text whose form the bound says (a list, a word) */
	PAM_CONFIG_PATH,    /* a file or directory name, '' = none */
};

/* One key as the listing gives it (a value: it may be copied). */
struct pam_config_key {
	const char *section;   /* "server" "rt" "dds" "log" "plant" "safety" "can" */
	char key[48];
	const char *alias;     /* NULL or a second accepted name */
	enum pam_config_type type;
	double min, max;       /* NUMBER, INTEGER in the key's unit; +-INFINITY: none */
	bool min_open, max_open;
	char names[96];        /* ENUM: "a|b|c"; else "" */
	const char *unit;      /* "" for none */
	const char *meaning;
	char bound[96];        /* as the messages and --describe-config say it */
	char default_text[64]; /* at the default rate and plant */
};

/* The sections in the order of the listing, blank-separated. */
const char *pam_config_sections(void);
/* The i-th key of the listing (0, 1, ...): [server] [rt] [dds] [log], [safety]
 * enabled, then [plant], [safety] and [can] in their libraries' order. 0, or
 * -1 past the last. */
int pam_config_key_at(size_t i, struct pam_config_key *out);
/* A section's key (or its alias). 0, or -1 with "unknown section [x] (sections:
 * ...)" or "[s] unknown key 'k' (pamhild --describe-config lists them)". */
int pam_config_find(const char *section, const char *key, struct pam_config_key *out,
		    char *msg, size_t len);

/* The value (as the INI file or a flag gives it) for a key, checked against
 * the key's own bound and against the defaults of the keys beside it. */
int pam_config_check(const char *section, const char *key, const char *value, char *msg,
		     size_t len);
/* The same for a number (a YAML number, a sweep's value). */
int pam_config_check_number(const char *section, const char *key, double value, char *msg,
			    size_t len);

/* pamhild's defaults: the [safety] and [can] sections at the default rate and
 * the Table 5 plant (config_build derives them again from the configured ones). */
void pam_config_defaults(struct server_config *c);
/* Checks the value and stores it in c; c is unchanged on error. [safety]
 * keys other than enabled go to c->safety, [plant] to c->params, [can] to c->can. */
int pam_config_apply(struct server_config *c, const char *section, const char *key,
		     const char *value, char *msg, size_t len);

/* The cross-field rules of the start state, after [plant]:
 * [server] initial_x_m <= max_contraction L0 and initial_pressure_MPa_gauge
 * <= p_S of [plant]. */
double pam_config_initial_x_max_m(const struct pam_params *p);
double pam_config_initial_pressure_max_MPa_gauge(const struct pam_params *p);
int pam_config_check_initial_state(const struct server_config *c, char *msg, size_t len);
/* [rt]: comms_priority below priority, cpu and comms_cpu below ncpu (the
 * machine's cores). */
int pam_config_check_threads(const struct server_config *c, long ncpu, char *msg, size_t len);

#endif /* SERVER_CONFIG_H */
