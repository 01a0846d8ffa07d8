/* emu_cli.c - pamrig-emu's command line and INI file (emu_cli.h). Each
 * option has a function of its own that returns 0, or 2 (the exit code of a
 * bad option) with the message on stderr.
 */
#include <getopt.h>
#include <ini.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emu_cli.h"
#include "emu_inject.h"

enum { OPT_CAN = 256, OPT_SET, OPT_PERIOD, OPT_SAMPLE, OPT_HB, OPT_FAULT, OPT_CLOCK,
       OPT_NO_STDIN, OPT_DURATION, OPT_LOG, OPT_TRACE, OPT_DESCRIBE, OPT_RT };

static const struct option longopts[] = {
	{ "iface", required_argument, NULL, 'i' },
	{ "config", required_argument, NULL, 'c' },
	{ "can", required_argument, NULL, OPT_CAN },
	{ "set", required_argument, NULL, OPT_SET },
	{ "period-ms", required_argument, NULL, OPT_PERIOD },
	{ "sample", required_argument, NULL, OPT_SAMPLE },
	{ "heartbeat-ms", required_argument, NULL, OPT_HB },
	{ "fault", required_argument, NULL, OPT_FAULT },
	{ "fault-clock", required_argument, NULL, OPT_CLOCK },
	{ "no-stdin", no_argument, NULL, OPT_NO_STDIN },
	{ "duration", required_argument, NULL, OPT_DURATION },
	{ "log", required_argument, NULL, OPT_LOG },
	{ "trace", required_argument, NULL, OPT_TRACE },
	{ "rt", required_argument, NULL, OPT_RT },
	{ "verbose", no_argument, NULL, 'v' },
	{ "describe-can", no_argument, NULL, OPT_DESCRIBE },
	{ "help", no_argument, NULL, 'h' },
	{ NULL, 0, NULL, 0 },
};

static void usage(FILE *out)
{
	fprintf(out,
		"usage: pamrig-emu [options]\n"
		"A CANopen CiA 401 node (the rig) whose outputs drive the PAM plant model and\n"
		"whose inputs report its pressure and position. docs/can.md has the frames.\n\n"
		"  -i, --iface IFACE        CAN interface (default: [can] iface, else vcan0)\n"
		"  -c, --config FILE        INI file: [can] keys as for pamhild, [plant] parameters\n"
		"      --can KEY=VALUE      set one [can] key (repeatable; see --describe-can)\n"
		"      --set NAME=VALUE     set one plant parameter, as pamsim --set (repeatable)\n"
		"      --period-ms MS       plant time per SYNC (default 1), or 'measured': the\n"
		"                           time between SYNCs, clamped to 0.01..100 ms\n"
		"      --sample WHEN        after-step (default: the TPDO answering SYNC k carries\n"
		"                           the state at SYNC k+1, as sim mode publishes it) or\n"
		"                           at-sync (the state at SYNC k, as a real node samples)\n"
		"      --heartbeat-ms MS    producer heartbeat (default: [can] heartbeat_period_ms)\n"
		"      --fault T:KIND[:ARG] inject KIND at T s (repeatable); stdin lines take the\n"
		"                           same form, or KIND[:ARG] for at once\n"
		"      --fault-clock CLOCK  plant (default: plant time, advanced by SYNC) or wall\n"
		"                           (seconds since start)\n"
		"      --no-stdin           do not read fault lines from stdin\n"
		"      --duration S         exit after S seconds (default: on quit, SIGINT, SIGTERM)\n"
		"      --log FILE           event log (default stderr): 'EMU <monotonic ns> t=<plant s> EVENT'\n"
		"      --trace FILE         CSV per SYNC: t_s,mono_ns,valve,u,damper,x_m,v_m_s,p_Pa,arm_m\n"
		"      --rt PRIO            run SCHED_FIFO at PRIO (1..99), as a real node answers\n"
		"                           in time; default: normal scheduling\n"
		"  -v, --verbose            log every proportional set point change\n"
		"      --describe-can       list the [can] keys and exit\n"
		"  -h, --help               this text\n\n"
		"faults (T = fault clock seconds):\n");
	pam_emu_fault_describe(out);
}

static void defaults(struct emu *e, struct emu_cli *cli)
{
	*cli = (struct emu_cli){ .hb_ms = -1 };
	pam_can_config_default(&e->cfg);
	snprintf(e->cfg.iface, sizeof e->cfg.iface, "vcan0");
	pam_params_table5(&e->params);
	e->period_s = 1e-3;
	e->use_stdin = true;
	e->log = stderr;
}

struct ini_ctx {
	struct emu *e;
	char msg[300];
	int failed;
};

static int on_ini(void *user, const char *section, const char *key, const char *value)
{
	struct ini_ctx *c = user;
	char msg[240];
	if (!strcmp(section, "can")) {
		if (pam_can_config_set(&c->e->cfg, key, value, msg, sizeof msg)) {
			snprintf(c->msg, sizeof c->msg, "%s", msg);
			c->failed = 1;
			return 0;
		}
	} else if (!strcmp(section, "plant")) {
		struct pam_error err;
		if (pam_params_set(&c->e->params, key, value, &err)) {
			snprintf(c->msg, sizeof c->msg, "[plant] %s", err.msg);
			c->failed = 1;
			return 0;
		}
	} /* other sections belong to pamhild */
	return 1;
}

static int opt_config(struct emu *e, const char *path)
{
	struct ini_ctx c = { .e = e };
	int rc = ini_parse(path, on_ini, &c);
	if (rc < 0) {
		fprintf(stderr, "pamrig-emu: --config %s: cannot read it\n", path);
		return 2;
	}
	if (c.failed || rc > 0) {
		fprintf(stderr, "pamrig-emu: --config %s: %s\n", path,
			c.failed ? c.msg : "INI syntax error");
		return 2;
	}
	return 0;
}

static int split_kv(const char *arg, char *key, size_t klen, const char **value)
{
	const char *eq = strchr(arg, '=');
	if (!eq || eq == arg || (size_t)(eq - arg) >= klen)
		return -1;
	memcpy(key, arg, (size_t)(eq - arg));
	key[eq - arg] = '\0';
	*value = eq + 1;
	return 0;
}

static int opt_can(struct emu *e, const char *arg)
{
	char key[64], msg[300];
	const char *value;
	if (split_kv(arg, key, sizeof key, &value)) {
		fprintf(stderr, "pamrig-emu: --can %s: expected KEY=VALUE\n", arg);
		return 2;
	}
	if (pam_can_config_set(&e->cfg, key, value, msg, sizeof msg)) {
		fprintf(stderr, "pamrig-emu: --can: %s\n", msg);
		return 2;
	}
	return 0;
}

static int opt_set(struct emu *e, const char *arg)
{
	char key[64];
	const char *value;
	struct pam_error err;
	if (split_kv(arg, key, sizeof key, &value)) {
		fprintf(stderr, "pamrig-emu: --set %s: expected NAME=VALUE\n", arg);
		return 2;
	}
	if (pam_params_set(&e->params, key, value, &err)) {
		fprintf(stderr, "pamrig-emu: --set: %s\n", err.msg);
		return 2;
	}
	return 0;
}

static int opt_period(struct emu *e, const char *arg)
{
	char *end;
	if (!strcmp(arg, "measured")) {
		e->period_s = 0;
		return 0;
	}
	e->period_s = strtod(arg, &end) * 1e-3;
	if (end == arg || *end || !(e->period_s >= 1e-5 && e->period_s <= 0.1)) {
		fprintf(stderr, "pamrig-emu: --period-ms %s: must be 0.01..100 or 'measured'\n", arg);
		return 2;
	}
	return 0;
}

/* An option of two words: *flag = true for word_true, false for word_false. */
static int opt_choice(const char *opt, const char *arg, const char *word_false,
		      const char *word_true, bool *flag)
{
	if (!strcmp(arg, word_true))
		*flag = true;
	else if (!strcmp(arg, word_false))
		*flag = false;
	else {
		fprintf(stderr, "pamrig-emu: --%s %s: must be %s or %s\n", opt, arg, word_false,
			word_true);
		return 2;
	}
	return 0;
}

/* An integer option in [min, max]. */
static int opt_int(const char *opt, const char *arg, int min, int max, int *out)
{
	char *end;
	*out = (int)strtol(arg, &end, 10);
	if (end == arg || *end || *out < min || *out > max) {
		fprintf(stderr, "pamrig-emu: --%s %s: must be %d..%d\n", opt, arg, min, max);
		return 2;
	}
	return 0;
}

static int opt_fault(struct emu *e, const char *arg)
{
	struct pam_emu_fault f;
	char msg[300];
	if (pam_emu_fault_parse(arg, &f, msg, sizeof msg)) {
		fprintf(stderr, "pamrig-emu: --fault: %s\n", msg);
		return 2;
	}
	if (!f.timed) {
		fprintf(stderr, "pamrig-emu: --fault %s: needs a time, T:%s\n", arg, arg);
		return 2;
	}
	if (emu_inject_schedule_add(e, &f, arg)) {
		fprintf(stderr, "pamrig-emu: --fault: at most %d faults\n", EMU_SCHEDULE_MAX);
		return 2;
	}
	return 0;
}

static int opt_duration(struct emu *e, const char *arg)
{
	char *end;
	e->duration_s = strtod(arg, &end);
	if (end == arg || *end || !(e->duration_s > 0 && e->duration_s <= 1e6)) {
		fprintf(stderr, "pamrig-emu: --duration %s: must be > 0 s\n", arg);
		return 2;
	}
	return 0;
}

/* One option. -1: go on; else the exit code. */
static int parse_option(struct emu *e, struct emu_cli *cli, int opt, const char *arg)
{
	switch (opt) {
	case 'i': cli->iface = arg; return -1;
	case 'c': return opt_config(e, arg) ? 2 : -1;
	case OPT_CAN: return opt_can(e, arg) ? 2 : -1;
	case OPT_SET: return opt_set(e, arg) ? 2 : -1;
	case OPT_PERIOD: return opt_period(e, arg) ? 2 : -1;
	case OPT_SAMPLE:
		return opt_choice("sample", arg, "after-step", "at-sync", &e->sample_at_sync) ? 2 : -1;
	case OPT_HB: return opt_int("heartbeat-ms", arg, 1, 10000, &cli->hb_ms) ? 2 : -1;
	case OPT_FAULT: return opt_fault(e, arg) ? 2 : -1;
	case OPT_CLOCK:
		return opt_choice("fault-clock", arg, "plant", "wall", &e->wall_clock_faults) ? 2 : -1;
	case OPT_NO_STDIN: e->use_stdin = false; return -1;
	case OPT_DURATION: return opt_duration(e, arg) ? 2 : -1;
	case OPT_RT: return opt_int("rt", arg, 1, 99, &e->rt_priority) ? 2 : -1;
	case OPT_LOG: cli->log_path = arg; return -1;
	case OPT_TRACE: cli->trace_path = arg; return -1;
	case 'v': e->verbose++; return -1;
	case OPT_DESCRIBE: pam_can_config_describe(stdout); return 0;
	case 'h': usage(stdout); return 0;
	default: usage(stderr); return 2;
	}
}

/* The whole once every option is in: the interface, the [can] and [plant]
 * sets as one, and the values derived from them. -1, or 2. */
static int finish(struct emu *e, const struct emu_cli *cli)
{
	char msg[300];
	struct pam_error err;
	if (cli->iface && pam_can_config_set(&e->cfg, "iface", cli->iface, msg, sizeof msg)) {
		fprintf(stderr, "pamrig-emu: --iface: %s\n", msg);
		return 2;
	}
	if (pam_can_config_validate(&e->cfg, msg, sizeof msg)) {
		fprintf(stderr, "pamrig-emu: %s\n", msg);
		return 2;
	}
	if (pam_params_validate(&e->params, &err)) {
		fprintf(stderr, "pamrig-emu: [plant] %s\n", err.msg);
		return 2;
	}
	if (fabs(e->params.pneu.p_atm_Pa - e->cfg.p_atm_Pa) > 1.0 &&
	    e->cfg.pressure.reference == PAM_CAN_GAUGE)
		fprintf(stderr, "pamrig-emu: warning: plant p_A = %g Pa but [can] p_atm = %g Pa: "
			"gauge readings will be offset\n", e->params.pneu.p_atm_Pa, e->cfg.p_atm_Pa);
	e->hb_period_ns = (int64_t)(cli->hb_ms > 0 ? (unsigned)cli->hb_ms : e->cfg.heartbeat_period_ms) *
			  1000000;
	e->load_kg = e->params.manip.load_kg;
	pam_can_config_to_map(&e->cfg, &e->map);
	return -1;
}

int emu_cli_parse(struct emu *e, struct emu_cli *cli, int argc, char **argv)
{
	int opt, rc;
	defaults(e, cli);
	while ((opt = getopt_long(argc, argv, "i:c:vh", longopts, NULL)) != -1)
		if ((rc = parse_option(e, cli, opt, optarg)) >= 0)
			return rc;
	if (optind < argc) {
		fprintf(stderr, "pamrig-emu: unexpected argument \"%s\" (see --help)\n", argv[optind]);
		return 2;
	}
	return finish(e, cli);
}
