/* config.h - pamhild's configuration: one INI file (parsed by libinih) and
 * command-line flags that override it. Every value is range-checked; an
 * error names the file and line (or the flag), the key and its bound.
 * Sections: [server] [rt] [dds] [log] here; [plant] goes to pam_params_set(),
 * [safety] to pam_safety_config_set(), [can] to the CAN layer.
 */
#ifndef CONFIG_H
#define CONFIG_H

#include <limits.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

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

#define CONFIG_MAX_ENTRIES 256

struct config_entry {
	char section[32];
	char key[64];
	char value[160];
	char origin[96];      /* "pamhild.ini:12" or "--rate" */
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

struct config_builder {
	struct config_entry e[CONFIG_MAX_ENTRIES];
	unsigned n;
};

void config_builder_init(struct config_builder *b);
/* Read an INI file into the builder. 0, or -1 with msg. */
int config_builder_read_file(struct config_builder *b, const char *path, char *msg, size_t len);
/* Add one value from the command line (section.key=value or a named flag). */
int config_builder_add(struct config_builder *b, const char *section, const char *key,
		       const char *value, const char *origin, char *msg, size_t len);
/* Add one --set argument, SECTION.KEY=VALUE. 0, or -1 with msg. */
int config_builder_add_set(struct config_builder *b, const char *arg, char *msg, size_t len);
/* Defaults, then every entry in order, then cross-checks. 0, or -1 with msg
 * and *cfg untouched. */
int config_build(const struct config_builder *b, struct server_config *cfg, char *msg, size_t len);
/* The keys of [server] [rt] [dds] [log] with bounds and defaults. */
void config_describe(FILE *out);
/* The effective configuration as an INI file. */
void config_print(const struct server_config *cfg, FILE *out);
const char *config_mode_name(enum hil_mode m);

#endif /* CONFIG_H */
