/* pamctl_disturb.c - `pamctl disturb KIND [ARGS] [--at T]`: one Disturbance
 * sample. One table says each kind's word, its FAULT_*, the words it takes
 * and their bounds (idl/pamhil_limits.h); the parser, the error messages
 * and the lines of `pamctl --help` are all read from it.
 */
#include <stdio.h>
#include <string.h>

#include "pamctl_client.h"
#include "pamctl_names.h"
#include "pamhil_limits.h"
#include "pamhil_topics.h"
#include "pamctl_verb_scan.h"

/* The words after a kind. */
enum disturb_args {
	ARGS_NONE,          /* separate, valve-stuck, clear */
	ARGS_VALUE,         /* a number in [lo, hi] */
	ARGS_SENSOR,        /* pressure|position */
	ARGS_SENSOR_VALUE,  /* pressure|position and a bias in the sensor's unit */
	ARGS_SENSOR_SIGMA,  /* pressure|position and a noise sigma (>= 0) in the sensor's unit */
};

static const struct disturb_kind {
	const char *word;     /* on the command line */
	int32_t kind;         /* pamhil_FAULT_* */
	enum disturb_args args;
	const char *value_name; /* ARGS_VALUE: the value's name in a message, with its unit */
	double lo, hi;          /* ARGS_VALUE: its bounds */
	const char *help;       /* its form in pamctl --help */
	bool help_new_line;     /* --help: starts a second line */
} kinds[] = {
	{"separate", pamhil_FAULT_LOAD_SEPARATION, ARGS_NONE, NULL, 0, 0, "separate [--at T]", false},
	{"load", pamhil_FAULT_LOAD_CHANGE, ARGS_VALUE, "disturb load KG", 0.0, PAMHIL_LOAD_MAX_KG,
	 "load KG [--at T]", false},
	{"sensor-bias", pamhil_FAULT_SENSOR_BIAS, ARGS_SENSOR_VALUE, NULL, 0, 0,
	 "sensor-bias pressure|position VALUE", false},
	{"sensor-stuck", pamhil_FAULT_SENSOR_STUCK, ARGS_SENSOR, NULL, 0, 0,
	 "sensor-stuck pressure|position", true},
	{"valve-stuck", pamhil_FAULT_VALVE_STUCK, ARGS_NONE, NULL, 0, 0, "valve-stuck", false},
	{"leak", pamhil_FAULT_LEAK, ARGS_VALUE, "disturb leak AREA_M2", 0.0, PAMHIL_LEAK_AREA_MAX_M2,
	 "leak AREA_M2", false},
	{"clear", pamhil_FAULT_CLEAR, ARGS_NONE, NULL, 0, 0, "clear", false},
	{"sensor-noise", pamhil_FAULT_SENSOR_NOISE, ARGS_SENSOR_SIGMA, NULL, 0, 0,
	 "sensor-noise pressure|position SIGMA", true},
};

/* A sensor bias or noise sigma as typed (MPa for pressure, m for position)
 * and in SI. */
struct sensor_unit {
	const char *value_name;
	double min, max;     /* as typed */
	double si_per_typed; /* the topic carries SI: Pa, m */
	double typed_per_si;
};
static const struct sensor_unit bias_units[] = {
	[pamhil_SENSOR_PRESSURE] = {"disturb sensor-bias pressure VALUE [MPa]",
				    -PAMHIL_SENSOR_BIAS_MAX_PA * 1e-6, PAMHIL_SENSOR_BIAS_MAX_PA * 1e-6,
				    1e6, 1e-6},
	[pamhil_SENSOR_POSITION] = {"disturb sensor-bias position VALUE [m]",
				    -PAMHIL_SENSOR_BIAS_MAX_M, PAMHIL_SENSOR_BIAS_MAX_M, 1.0, 1.0},
};
static const struct sensor_unit sigma_units[] = {
	[pamhil_SENSOR_PRESSURE] = {"disturb sensor-noise pressure SIGMA [MPa]", 0.0,
				    PAMHIL_SENSOR_NOISE_MAX_PA * 1e-6, 1e6, 1e-6},
	[pamhil_SENSOR_POSITION] = {"disturb sensor-noise position SIGMA [m]", 0.0,
				    PAMHIL_SENSOR_NOISE_MAX_M, 1.0, 1.0},
};

/* the unit table of a kind that takes a sensor value */
static const struct sensor_unit *sensor_unit(const struct disturb_kind *k, int32_t channel)
{
	return k->args == ARGS_SENSOR_SIGMA ? &sigma_units[channel] : &bias_units[channel];
}

static size_t words_after(const struct disturb_kind *k)
{
	static const size_t n[] = {[ARGS_NONE] = 0, [ARGS_VALUE] = 1, [ARGS_SENSOR] = 1,
				   [ARGS_SENSOR_VALUE] = 2, [ARGS_SENSOR_SIGMA] = 2};
	return n[k->args];
}

static bool has_sensor(const struct disturb_kind *k)
{
	return k->args == ARGS_SENSOR || k->args == ARGS_SENSOR_VALUE || k->args == ARGS_SENSOR_SIGMA;
}

static bool has_sensor_value(const struct disturb_kind *k)
{
	return k->args == ARGS_SENSOR_VALUE || k->args == ARGS_SENSOR_SIGMA;
}

static bool has_value(const struct disturb_kind *k)
{
	return k->args == ARGS_VALUE || has_sensor_value(k);
}

/* "separate, load, ... leak or clear" */
static void kind_list(char *out, size_t len)
{
	size_t used = 0;
	out[0] = '\0';
	for (size_t i = 0; i < N_OF(kinds) && used < len; i++)
		used += (size_t)snprintf(out + used, len - used, "%s%s",
					 i == 0 ? "" : i + 1 == N_OF(kinds) ? " or " : ", ",
					 kinds[i].word);
}

void pamctl_disturb_usage(FILE *f)
{
	fputs("  disturb", f);
	for (size_t i = 0; i < N_OF(kinds); i++)
		fprintf(f, "%s%s", i == 0 ? " " : kinds[i].help_new_line ? "\n          | " : " | ",
			kinds[i].help);
	fputs("\n                                     (pressure in MPa, position in m, T plant time "
	      "[s])\n",
	      f);
}

static const struct disturb_kind *find_kind(const char *word)
{
	char list[160], msg[256];
	for (size_t i = 0; i < N_OF(kinds); i++)
		if (strcmp(word, kinds[i].word) == 0)
			return &kinds[i];
	kind_list(list, sizeof list);
	snprintf(msg, sizeof msg, "disturb: kind '%s' is unknown: must be %s", word, list);
	pamctl_usage_error(msg);
	return NULL;
}

static int parse_channel(const char *verb, const char *text, int32_t *out)
{
	char msg[160];
	if (text == NULL) {
		snprintf(msg, sizeof msg, "%s: missing sensor (pressure or position)", verb);
		return pamctl_usage_error(msg);
	}
	*out = pamctl_sensor_from_name(text);
	if (*out < 0) {
		snprintf(msg, sizeof msg, "%s: sensor '%s' is unknown: must be pressure or position",
			 verb, text);
		return pamctl_usage_error(msg);
	}
	return 0;
}

/* The words after the kind into d. 0, or the usage code (printed). */
static int parse_kind_args(const struct disturb_kind *k, const char *const *pos, size_t npos,
			   pamhil_Disturbance *d)
{
	struct pamctl_err err;
	char verb[48];
	const char *arg1 = npos > 1 ? pos[1] : NULL, *arg2 = npos > 2 ? pos[2] : NULL;
	d->kind = k->kind;
	if (k->args == ARGS_VALUE &&
	    pamctl_parse_double(arg1, k->value_name, k->lo, k->hi, &d->value, &err) < 0)
		return pamctl_usage_error(err.msg);
	snprintf(verb, sizeof verb, "disturb %s", k->word);
	if (has_sensor(k) && parse_channel(verb, arg1, &d->channel) != 0)
		return PAMCTL_EXIT_USAGE;
	if (has_sensor_value(k)) {
		const struct sensor_unit *u = sensor_unit(k, d->channel);
		double typed;
		if (pamctl_parse_double(arg2, u->value_name, u->min, u->max, &typed, &err) < 0)
			return pamctl_usage_error(err.msg);
		d->value = typed * u->si_per_typed;
	}
	if (npos > words_after(k) + 1) {
		snprintf(err.msg, sizeof err.msg, "disturb %s: unexpected argument '%s'", k->word,
			 pos[words_after(k) + 1]);
		return pamctl_usage_error(err.msg);
	}
	return 0;
}

/* "disturb sensor_bias pressure 0.1 at plant time 2 s: acknowledged by ..." */
static void print_ack(const struct disturb_kind *k, const pamhil_Disturbance *d, uint32_t rig_id)
{
	printf("disturb %s", pamhil_fault_name(d->kind));
	if (has_sensor(k))
		printf(" %s", pamhil_sensor_name(d->channel));
	if (has_value(k))
		printf(" %g", has_sensor_value(k) ? d->value * sensor_unit(k, d->channel)->typed_per_si
						  : d->value);
	if (d->at_time_s >= 0.0)
		printf(" at plant time %g s", d->at_time_s);
	else
		printf(" now");
	printf(": acknowledged by pamhild rig %u\n", rig_id);
}

int pamctl_verb_disturb(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--at", .takes_value = true}};
	const char *pos[3];
	size_t npos;
	struct pamctl_err err;
	char list[160];
	SCAN_OR_USAGE("disturb", flags, pos, npos);
	if (npos == 0) {
		kind_list(list, sizeof list);
		snprintf(err.msg, sizeof err.msg, "disturb: missing kind (%s)", list);
		return pamctl_usage_error(err.msg);
	}
	pamhil_Disturbance d = {.rig_id = opt->rig_id, .at_time_s = -1.0, .channel = 0};
	const struct disturb_kind *k = find_kind(pos[0]);
	if (k == NULL)
		return PAMCTL_EXIT_USAGE;
	int rc = parse_kind_args(k, pos, npos, &d);
	if (rc != 0)
		return rc;
	if (flags[0].present && pamctl_parse_double(flags[0].value, "disturb --at T [s of plant time]",
						    0.0, PAMHIL_FAULT_TIME_MAX_S, &d.at_time_s, &err) < 0)
		return pamctl_usage_error(err.msg);
	struct pamhil_client *c = pamctl_client_open(opt);
	if (c == NULL)
		return PAMCTL_EXIT_NO_SERVER;
	rc = pamctl_client_wait_server(c, opt, NULL);
	if (rc == PAMCTL_EXIT_OK && pamhil_client_disturb(c, d.kind, d.at_time_s, d.value, d.channel) != 0) {
		pamctl_client_fail(c, "disturb");
		rc = PAMCTL_EXIT_NO_SERVER;
	}
	if (rc == PAMCTL_EXIT_OK)
		print_ack(k, &d, opt->rig_id);
	pamhil_client_close(c);
	return rc;
}
