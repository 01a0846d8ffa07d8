/* pamctl.c - the command-line client of pamhild: global options and the
 * verb table. `pamctl [--rig-id N] [--domain N] [--timeout S] VERB ...`;
 * exit 0 ok, 1 no server / timeout, 2 bad usage (docs/topics.md).
 */
#include <stdio.h>
#include <string.h>

#include "pamctl_args.h"
#include "pamhil_limits.h"
#include "pamctl_session.h"
#include "pamctl_verbs.h"
#include "pamhil_security.h"

#define DEFAULT_TIMEOUT_S 5.0

static const struct verb {
	const char *name;
	int (*run)(const struct pamctl_opts *opt, int argc, char **argv);
} verbs[] = {
	{"valve", pamctl_verb_valve},
	{"operator", pamctl_verb_operator},
	{"disturb", pamctl_verb_disturb},
	{"status", pamctl_verb_status},
	{"watch", pamctl_verb_watch},
	{"record", pamctl_verb_record},
	{"scenario", pamctl_verb_scenario},
	{"excite", pamctl_verb_excite},
	{"safety", pamctl_verb_safety},
	{"record-server", pamctl_verb_record_server},
	{"reset-plant", pamctl_verb_reset_plant},
	{"step", pamctl_verb_step},
};

static void usage(FILE *f)
{
	fputs("usage: pamctl [--rig-id N] [--domain N] [--timeout S] [--security DIR/NAME] VERB ...\n"
	      "  valve fill|hold|exhaust|prop U [--repeat HZ] [--for DURATION]\n"
	      "  operator Q                         operator force [N], up positive\n",
	      f);
	pamctl_disturb_usage(f);
	fputs("  status [--json]                    the latest ServerStatus\n"
	      "  watch [--all] [--for DURATION]     one line per PlantState (~10 lines/s unless --all)\n"
	      "  record FILE.csv --for DURATION     every PlantState into CSV\n"
	      "  record FILE.mcap --for DURATION    every topic of the rig into MCAP (JSON messages)\n"
	      "  scenario lift-lower|separation [--json]\n"
	      "  excite [--duration S] [--seed N] [--record FILE] [--range LO,HI]\n"
	      "         [--noise-position M] [--noise-pressure MPA] [--signal prbs|chirp|mixed]\n"
	      "                                     a seeded valve-mode PRBS and a proportional chirp\n"
	      "                                     within X_M in [LO, HI] m, recorded for pamsim identify\n"
	      "  safety reset | safety status [--json]\n"
	      "  record-server start NAME | stop    the server's own recording (CSV, or MCAP for\n"
	      "                                     NAME.mcap), a file name in its [log] record_dir\n"
	      "  reset-plant                        plant back to rest, faults cleared\n"
	      "  step [N]                           lockstep: advance N periods (default 1)\n"
	      "defaults: --rig-id 1 --domain 0 --timeout 5s. DURATION: 10s, 500ms, 2min.\n"
	      "--security DIR/NAME: DDS Security with the identity pamhil-keys made (docs/security.md).\n"
	      "exit: 0 ok, 1 no server or timeout, 2 bad usage.\n",
	      f);
}

/* the files of --security, before any verb: one line naming the file and the reason */
static int check_security(const struct pamctl_opts *opt)
{
	struct pamhil_security sec;
	char msg[PAMHIL_SECURITY_MSG_MAX];
	if (opt->domain > PAMHIL_SECURITY_DOMAIN_MAX) {
		fprintf(stderr, "pamctl: security: --domain %u: the governance covers domains 0..%u only\n",
			opt->domain, PAMHIL_SECURITY_DOMAIN_MAX);
		return -1;
	}
	if (pamhil_security_load(&sec, opt->security, 0, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamctl: %s\n", msg);
		return -1;
	}
	return 0;
}

int main(int argc, char **argv)
{
	struct pamctl_opts opt = {
		.rig_id = PAMHIL_RIG_ID_DEFAULT,
		.domain = 0,
		.timeout_s = DEFAULT_TIMEOUT_S,
	};
	struct pamctl_err err;
	int i = 1;
	for (; i < argc && strncmp(argv[i], "--", 2) == 0; i++) {
		const char *a = argv[i];
		const char *v = i + 1 < argc ? argv[i + 1] : NULL;
		uint64_t n;
		if (strcmp(a, "--help") == 0) {
			usage(stdout);
			return PAMCTL_EXIT_OK;
		} else if (strcmp(a, "--rig-id") == 0) {
			if (pamctl_parse_u64(v, "--rig-id", 0, PAMHIL_RIG_ID_MAX, &n, &err) < 0)
				return pamctl_usage_error(err.msg);
			opt.rig_id = (uint32_t)n;
		} else if (strcmp(a, "--domain") == 0) {
			if (pamctl_parse_u64(v, "--domain", 0, PAMHIL_DOMAIN_MAX, &n, &err) < 0)
				return pamctl_usage_error(err.msg);
			opt.domain = (uint32_t)n;
		} else if (strcmp(a, "--security") == 0) {
			if (v == NULL || v[0] == '\0')
				return pamctl_usage_error("--security: needs DIR/NAME (made by pamhil-keys add)");
			opt.security = v;
		} else if (strcmp(a, "--timeout") == 0) {
			if (pamctl_parse_duration(v, "--timeout", 0.1, 3600.0, &opt.timeout_s, &err) < 0)
				return pamctl_usage_error(err.msg);
		} else {
			snprintf(err.msg, sizeof err.msg,
				 "unknown option %s (global options: --rig-id, --domain, --timeout, --security; "
				 "they come before the verb)",
				 a);
			return pamctl_usage_error(err.msg);
		}
		i++; /* the value */
	}
	if (opt.security != NULL && check_security(&opt) != 0)
		return PAMCTL_EXIT_USAGE;
	if (i >= argc) {
		usage(stderr);
		return PAMCTL_EXIT_USAGE;
	}
	if (strcmp(argv[i], "help") == 0) {
		usage(stdout);
		return PAMCTL_EXIT_OK;
	}
	for (size_t k = 0; k < sizeof verbs / sizeof verbs[0]; k++)
		if (strcmp(argv[i], verbs[k].name) == 0)
			return verbs[k].run(&opt, argc - i - 1, argv + i + 1);
	snprintf(err.msg, sizeof err.msg, "unknown verb '%s' (pamctl --help lists them)", argv[i]);
	return pamctl_usage_error(err.msg);
}
