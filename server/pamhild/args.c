/* args.c - pamhild's command line (see args.h). A flag is a short name for
 * one config key: one table serves getopt and the config builder. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"

static void usage(FILE *out)
{
	fprintf(out,
		"usage: pamhild [--config FILE] [--mode sim|lockstep|rig] [--rate HZ] [--rig-id N]\n"
		"               [--domain N] [--security DIR/NAME] [--cpu N] [--priority N] [--duration SECONDS]\n"
		"               [--record FILE.csv|FILE.mcap] [--record-dir DIR] [--can IFACE] [--require-rt]\n"
		"               [--stimulus FILE] [--seed N]\n"
		"               [--set SECTION.KEY=VALUE]...\n"
		"               [--quiet | --verbose] [--describe-config] [--print-config]\n"
		"Runs the PAM manipulator plant of Kotkas et al. (2022) in real time and serves it\n"
		"over DDS (see docs/topics.md). Flags override the config file; --set reaches any key,\n"
		"e.g. --set plant.m=20 --set safety.v_max_m_s=3. --describe-config lists every key.\n"
		"Cyclone DDS reads CYCLONEDDS_URI: pin it to an interface (tests/cyclonedds-loopback.xml).\n"
		"--security DIR/NAME: DDS Security with the identity pamhil-keys made (docs/security.md);\n"
		"rig mode refuses to run without it unless [dds] insecure = true.\n");
}

/* the flags that set one config key; value NULL: the flag's argument */
static const struct key_flag {
	const char *name, *section, *key, *value;
} key_flags[] = {
	{"mode", "server", "mode", NULL},
	{"rate", "server", "rate_hz", NULL},
	{"rig-id", "server", "rig_id", NULL},
	{"domain", "dds", "domain", NULL},
	{"security", "dds", "security", NULL},
	{"cpu", "rt", "cpu", NULL},
	{"priority", "rt", "priority", NULL},
	{"duration", "server", "duration_s", NULL},
	{"record", "log", "record", NULL},
	{"record-dir", "log", "record_dir", NULL},
	{"can", "can", "iface", NULL},
	{"stimulus", "server", "stimulus", NULL},
	{"seed", "server", "seed", NULL},
	{"require-rt", "rt", "require_rt", "true"},
	{"quiet", "log", "verbosity", "0"},
	{"verbose", "log", "verbosity", "2"},
};
#define N_KEY_FLAGS (sizeof key_flags / sizeof key_flags[0])
#define KEY_FLAG_BASE 256 /* getopt values of the table's flags: 256 + index */

enum { OPT_CONFIG = 'c', OPT_SET = 's', OPT_DESCRIBE = 'D', OPT_PRINT = 'P', OPT_HELP = 'h' };

static const struct option *options(void)
{
	static struct option opts[N_KEY_FLAGS + 6];
	if (opts[0].name != NULL)
		return opts;
	unsigned n = 0;
	for (unsigned i = 0; i < N_KEY_FLAGS; i++)
		opts[n++] = (struct option){key_flags[i].name,
					    key_flags[i].value ? no_argument : required_argument, NULL,
					    (int)(KEY_FLAG_BASE + i)};
	opts[n++] = (struct option){"config", required_argument, NULL, OPT_CONFIG};
	opts[n++] = (struct option){"set", required_argument, NULL, OPT_SET};
	opts[n++] = (struct option){"describe-config", no_argument, NULL, OPT_DESCRIBE};
	opts[n++] = (struct option){"print-config", no_argument, NULL, OPT_PRINT};
	opts[n++] = (struct option){"help", no_argument, NULL, OPT_HELP};
	return opts;
}

static int add_key_flag(struct config_builder *b, const struct key_flag *f, const char *arg)
{
	char origin[32], msg[256];
	snprintf(origin, sizeof origin, "--%s", f->name);
	if (config_builder_add(b, f->section, f->key, f->value ? f->value : arg, origin, msg,
			       sizeof msg) != 0) {
		fprintf(stderr, "pamhild: %s\n", msg);
		return -1;
	}
	return 0;
}

/* the config file first, whatever the order of the flags */
static int read_config_file(struct config_builder *b, int argc, char **argv)
{
	const char *path = NULL;
	char msg[512];
	for (int i = 1; i < argc - 1; i++)
		if (strcmp(argv[i], "--config") == 0)
			path = argv[i + 1];
	for (int i = 1; i < argc; i++)
		if (strncmp(argv[i], "--config=", 9) == 0)
			path = argv[i] + 9;
	if (path != NULL && config_builder_read_file(b, path, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamhild: %s\n", msg);
		return -1;
	}
	return 0;
}

/* one option: 0 to go on, -1 on an error (reported) */
static int take_option(struct config_builder *b, int o, char **argv, bool *print_config)
{
	char msg[512];
	if (o >= KEY_FLAG_BASE && o < KEY_FLAG_BASE + (int)N_KEY_FLAGS)
		return add_key_flag(b, &key_flags[o - KEY_FLAG_BASE], optarg);
	switch (o) {
	case OPT_CONFIG:
		return 0; /* read first */
	case OPT_SET:
		if (config_builder_add_set(b, optarg, msg, sizeof msg) == 0)
			return 0;
		fprintf(stderr, "pamhild: %s\n", msg);
		return -1;
	case OPT_DESCRIBE:
		config_describe(stdout);
		exit(0);
	case OPT_PRINT:
		*print_config = true;
		return 0;
	case OPT_HELP:
		usage(stdout);
		exit(0);
	default:
		fprintf(stderr, "pamhild: unknown or incomplete option '%s' (pamhild --help)\n",
			argv[optind - 1]);
		return -1;
	}
}

int pamhild_parse_args(int argc, char **argv, struct server_config *cfg, bool *print_config)
{
	static struct config_builder b; /* big: off the stack */
	char msg[512];
	int o;

	config_builder_init(&b);
	if (read_config_file(&b, argc, argv) != 0)
		return -1;
	opterr = 0;
	while ((o = getopt_long(argc, argv, "", options(), NULL)) != -1)
		if (take_option(&b, o, argv, print_config) != 0)
			return -1;
	if (optind < argc) {
		fprintf(stderr, "pamhild: unexpected argument '%s' (pamhild --help)\n", argv[optind]);
		return -1;
	}
	if (config_build(&b, cfg, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamhild: %s\n", msg);
		return -1;
	}
	return 0;
}
