/* emu_faults.c - parse and describe pamrig-emu's fault commands (see
 * emu_faults.h). One table holds each kind's name, arguments, bounds and
 * default, so --help and the parser agree; a second says what each shape of
 * arguments takes.
 */
#include "emu_faults.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum arg_spec { ARG_NONE, ARG_VALUE, ARG_OPT_VALUE, ARG_OPT_INTEGER, ARG_CHANNEL,
		ARG_CHANNEL_VALUE };

/* How many arguments a shape takes, whether the first names a channel (the
 * value, if any, follows it), and whether the value must be an integer. */
static const struct arg_shape {
	int min, max;
	int channel;
	bool integer;
} shapes[] = {
	[ARG_NONE] = { 0, 0, 0, false },
	[ARG_VALUE] = { 1, 1, 0, false },
	[ARG_OPT_VALUE] = { 0, 1, 0, false },
	[ARG_OPT_INTEGER] = { 0, 1, 0, true },
	[ARG_CHANNEL] = { 1, 1, 1, false },
	[ARG_CHANNEL_VALUE] = { 2, 2, 1, false },
};

struct kind_def {
	const char *name;
	enum arg_spec args;
	double lo, hi, def;
	const char *arg_help;
	const char *help;
};

static const struct kind_def kinds[PAM_EMU_FAULT_COUNT] = {
	[PAM_EMU_VALVE_STUCK] = { "valve-stuck", ARG_NONE, 0, 0, 0, "",
				  "the valve keeps the mode it has now (damper still obeys)" },
	[PAM_EMU_SENSOR_BIAS] = { "sensor-bias", ARG_CHANNEL_VALUE, -1e7, 1e7, 0,
				  ":pressure|position:VALUE",
				  "add VALUE (Pa, or m of the sensor's quantity) to a reading" },
	[PAM_EMU_SENSOR_STUCK] = { "sensor-stuck", ARG_CHANNEL, 0, 0, 0, ":pressure|position",
				   "freeze a reading at its current value" },
	[PAM_EMU_LEAK] = { "leak", ARG_VALUE, 0, 1e-3, 0, ":AREA_m2",
			   "extra orifice to atmosphere (0 closes it)" },
	[PAM_EMU_LOAD] = { "load", ARG_VALUE, 0, 1000, 0, ":KG", "load mass becomes KG" },
	[PAM_EMU_LOAD_SEPARATION] = { "load-separation", ARG_NONE, 0, 0, 0, "",
				      "load mass becomes 0" },
	[PAM_EMU_CLEAR] = { "clear", ARG_NONE, 0, 0, 0, "",
			    "clear valve, sensor, leak and CAN faults (not the load)" },
	[PAM_EMU_HEARTBEAT_STOP] = { "heartbeat-stop", ARG_NONE, 0, 0, 0, "",
				     "stop sending heartbeats (PDOs go on)" },
	[PAM_EMU_HEARTBEAT_RESUME] = { "heartbeat-resume", ARG_NONE, 0, 0, 0, "",
				       "send heartbeats again" },
	[PAM_EMU_PDO_STOP] = { "pdo-stop", ARG_NONE, 0, 0, 0, "",
			       "stop answering SYNC with TPDOs (heartbeat goes on)" },
	[PAM_EMU_PDO_RESUME] = { "pdo-resume", ARG_NONE, 0, 0, 0, "", "answer SYNC again" },
	[PAM_EMU_BUS_OFF] = { "bus-off", ARG_OPT_VALUE, 0, 60, 0.5, "[:SECONDS]",
			      "error frame BUSOFF, node silent, error frame RESTARTED after SECONDS" },
	[PAM_EMU_ERROR_PASSIVE] = { "error-passive", ARG_OPT_VALUE, 0, 60, 0.5, "[:SECONDS]",
				    "error frame CRTL error-passive, back to active after SECONDS" },
	[PAM_EMU_ERROR_BURST] = { "error-burst", ARG_OPT_INTEGER, 1, 1000, 20, "[:N]",
				  "N bus-error frames, TEC +8 each (warning at 96, passive at "
				  "128, bus-off at 256), then -1 per SYNC answered" },
	[PAM_EMU_LINK_DOWN] = { "link-down", ARG_OPT_VALUE, 0, 60, 0.5, "[:SECONDS]",
				"set the interface down for SECONDS (needs CAP_NET_ADMIN)" },
	[PAM_EMU_RESET] = { "reset", ARG_NONE, 0, 0, 0, "",
			    "node reboots: boot-up message, pre-operational" },
	[PAM_EMU_PREOP] = { "preop", ARG_NONE, 0, 0, 0, "",
			    "node falls back to pre-operational by itself" },
	[PAM_EMU_EMCY] = { "emcy", ARG_OPT_INTEGER, 0, 65535, 0x1000, "[:CODE]",
			   "send an EMCY (0x1000 generic; 0 = error reset)" },
	[PAM_EMU_GARBAGE] = { "garbage", ARG_NONE, 0, 0, 0, "",
			      "send 5 malformed frames (unknown id, short TPDO2, out-of-range "
			      "TPDO2, bad heartbeat state, TPDO1 remote request)" },
	[PAM_EMU_QUIT] = { "quit", ARG_NONE, 0, 0, 0, "", "exit (status 0)" },
};

static const char *const channel_names[] = {
	[PAM_EMU_CH_PRESSURE] = "pressure",
	[PAM_EMU_CH_POSITION] = "position",
};

#define TOKENS_MAX 5 /* time, kind, and up to two arguments; a fifth is one too many */

/* The fault text without its blanks, cut at ':'. */
struct tokens {
	char buf[160];
	char *tok[TOKENS_MAX];
	int n;
};

const char *pam_emu_fault_name(int kind)
{
	return kind >= 0 && kind < PAM_EMU_FAULT_COUNT ? kinds[kind].name : "invalid";
}

static bool parse_double(const char *s, double *out)
{
	char *end;
	errno = 0;
	double v;
	if (s[0] == '0' && (s[1] == 'x' || s[1] == 'X'))
		v = (double)strtoul(s, &end, 16);
	else
		v = strtod(s, &end);
	if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v))
		return false;
	*out = v;
	return true;
}

/* text (leading blanks skipped) into t. 0, or -1 when empty or too long. */
static int split(const char *text, struct tokens *t, char *msg, size_t msglen)
{
	size_t len = strlen(text);
	while (len && isspace((unsigned char)text[len - 1]))
		len--;
	if (len == 0 || len >= sizeof t->buf) {
		snprintf(msg, msglen, "fault \"%.*s\": empty or longer than %zu characters",
			 (int)(len > 60 ? 60 : len), text, sizeof t->buf - 1);
		return -1;
	}
	memcpy(t->buf, text, len);
	t->buf[len] = '\0';
	t->n = 0;
	for (char *p = t->buf, *s; t->n < TOKENS_MAX && (s = strsep(&p, ":")); )
		t->tok[t->n++] = s;
	return 0;
}

/* A leading number is the time. The index of the kind's token, or -1. */
static int parse_time(const char *text, const struct tokens *t, struct pam_emu_fault *f,
		      char *msg, size_t msglen)
{
	double t_s;
	if (t->n == 0 || !parse_double(t->tok[0], &t_s))
		return 0;
	if (t_s < 0) {
		snprintf(msg, msglen, "fault \"%s\": time %g s must be >= 0", text, t_s);
		return -1;
	}
	f->timed = true;
	f->t_s = t_s;
	return 1;
}

static int find_kind(const char *name)
{
	for (int k = 0; k < PAM_EMU_FAULT_COUNT; k++)
		if (!strcmp(name, kinds[k].name))
			return k;
	return -1;
}

static int parse_channel(const struct kind_def *k, const char *s, int *channel, char *msg,
			 size_t msglen)
{
	for (int c = 0; c < (int)(sizeof channel_names / sizeof channel_names[0]); c++)
		if (!strcmp(s, channel_names[c])) {
			*channel = c;
			return 0;
		}
	snprintf(msg, msglen, "fault %s: channel \"%s\" must be pressure or position", k->name, s);
	return -1;
}

static int parse_value(const struct kind_def *k, const char *s, double *value, char *msg,
		       size_t msglen)
{
	double v;
	if (!parse_double(s, &v)) {
		snprintf(msg, msglen, "fault %s: \"%s\" is not a number", k->name, s);
		return -1;
	}
	if (v < k->lo || v > k->hi) {
		snprintf(msg, msglen, "fault %s: %g must be %g..%g", k->name, v, k->lo, k->hi);
		return -1;
	}
	if (shapes[k->args].integer && v != floor(v)) {
		snprintf(msg, msglen, "fault %s: %g must be an integer", k->name, v);
		return -1;
	}
	*value = v;
	return 0;
}

/* The arguments after the kind, as its shape says. */
static int parse_args(const struct kind_def *k, char *const *a, int nargs,
		      struct pam_emu_fault *f, char *msg, size_t msglen)
{
	const struct arg_shape *s = &shapes[k->args];
	if (nargs < s->min || nargs > s->max) {
		snprintf(msg, msglen, "fault %s: takes %s%s", k->name,
			 *k->arg_help ? "" : "no argument", k->arg_help);
		return -1;
	}
	f->value = k->def;
	if (s->channel && parse_channel(k, a[0], &f->channel, msg, msglen))
		return -1;
	if (nargs > s->channel)
		return parse_value(k, a[s->channel], &f->value, msg, msglen);
	return 0;
}

int pam_emu_fault_parse(const char *text, struct pam_emu_fault *out, char *msg, size_t msglen)
{
	struct tokens t;
	struct pam_emu_fault f = { 0 };
	while (isspace((unsigned char)*text))
		text++;
	if (split(text, &t, msg, msglen))
		return -1;
	int i = parse_time(text, &t, &f, msg, msglen);
	if (i < 0)
		return -1;
	if (i >= t.n || !t.tok[i][0]) {
		snprintf(msg, msglen, "fault \"%s\": no kind (see pamrig-emu --help)", t.buf);
		return -1;
	}
	if ((f.kind = find_kind(t.tok[i])) < 0) {
		snprintf(msg, msglen, "fault kind \"%s\": unknown (see pamrig-emu --help)", t.tok[i]);
		return -1;
	}
	if (parse_args(&kinds[f.kind], &t.tok[i + 1], t.n - i - 1, &f, msg, msglen))
		return -1;
	*out = f;
	return 0;
}

void pam_emu_fault_describe(FILE *out)
{
	for (int k = 0; k < PAM_EMU_FAULT_COUNT; k++) {
		char name[48];
		snprintf(name, sizeof name, "%s%s", kinds[k].name, kinds[k].arg_help);
		fprintf(out, "  %-34s %s\n", name, kinds[k].help);
	}
}
