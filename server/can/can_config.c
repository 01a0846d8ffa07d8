/* can_config.c - the [can] config keys: one table gives each key its type,
 * bounds and help text, so that parsing, range checks, --describe and the
 * written-out config cannot drift apart. Startup only (not RT).
 */
#include "can_config.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

void pam_can_config_default(struct pam_can_config *c)
{
	memset(c, 0, sizeof *c);
	snprintf(c->iface, sizeof c->iface, "can0");
	c->node_id = 1;
	c->bitrate = 500000;
	c->fd = false;
	c->rx_all = false;
	c->heartbeat_timeout_ms = 300;
	c->heartbeat_period_ms = 100;
	c->pdo_stale_syncs = 3;
	c->nmt_retry_ms = 200;
	c->sync_counter = 0;
	c->velocity_filter_ms = 2.0;
	c->p_atm_Pa = 1.0e5; /* the plant's p_A (model notes: 0.1 MPa absolute) */
	c->lever_K = 5.0;    /* Table 5 */
	c->do_bytes = 1;
	c->di_bytes = 1;
	c->ao_channels = 1;
	c->ai_channels = 2;
	c->bit_fill = 0;
	c->bit_exhaust = 1;
	c->bit_damper = 2;
	c->bit_prop = 3;
	c->in_bit_lower_stop = 0;
	c->in_bit_upper_stop = 1;
	c->in_bit_damper = 2;
	c->pressure = (struct pam_can_analog_cfg){ 0, 32000, 0.0, 1.0, PAM_CAN_UNIT_MPA,
						    PAM_CAN_GAUGE, 0 };
	c->position = (struct pam_can_analog_cfg){ -32000, 32000, -0.4, 0.4, PAM_CAN_UNIT_M,
						    PAM_CAN_CONTRACTION, 1 };
	c->prop_raw_min = 0;
	c->prop_raw_max = 32000;
	c->prop_channel = 0;
}

enum key_type { T_STR, T_UINT, T_INT, T_DOUBLE, T_BOOL, T_ENUM };

struct key_def {
	const char *key;
	enum key_type type;
	size_t off;
	double lo, hi;           /* numeric bounds (inclusive) */
	const char *const *names; /* T_ENUM: NULL-terminated, index = value */
	const char *unit;
	const char *help;
};

static const char *const pressure_units[] = { "Pa", "kPa", "MPa", "bar", NULL };
static const char *const length_units[] = { "m", "mm", NULL };
static const char *const pressure_refs[] = { "gauge", "absolute", NULL };
static const char *const quantities[] = { "contraction", "arm", NULL };
static const char *const rx_filters[] = { "node", "all", NULL };

#define OFF(f) offsetof(struct pam_can_config, f)

static const struct key_def keys[] = {
	{ "iface", T_STR, OFF(iface), 1, PAM_CAN_IFACE_MAX - 1, NULL, "",
	  "SocketCAN interface (can0, vcan0, ...)" },
	{ "node_id", T_UINT, OFF(node_id), 1, 127, NULL, "", "CANopen node id n of the rig" },
	{ "bitrate", T_UINT, OFF(bitrate), 10000, 1000000, NULL, "bit/s",
	  "note only: set the bus rate with ip link (docs/can.md)" },
	{ "fd", T_BOOL, OFF(fd), 0, 1, NULL, "", "send CAN FD frames (interface mtu 72)" },
	{ "rx_filter", T_ENUM, OFF(rx_all), 0, 1, rx_filters, "",
	  "node: kernel passes only the node's ids; all: every id (foreign ones counted)" },
	{ "heartbeat_timeout_ms", T_UINT, OFF(heartbeat_timeout_ms), 10, 60000, NULL, "ms",
	  "no heartbeat this long -> heartbeat_lost (consumer time, 0x1016)" },
	{ "heartbeat_period_ms", T_UINT, OFF(heartbeat_period_ms), 1, 10000, NULL, "ms",
	  "the node's producer heartbeat time (0x1017); must be < heartbeat_timeout_ms" },
	{ "pdo_stale_syncs", T_UINT, OFF(pdo_stale_syncs), 1, 10000, NULL, "SYNCs",
	  "no TPDO2 for this many SYNCs -> pdo_stale" },
	{ "nmt_retry_ms", T_UINT, OFF(nmt_retry_ms), 10, 60000, NULL, "ms",
	  "least time between two NMT starts to a node that reports pre-operational" },
	{ "sync_counter", T_UINT, OFF(sync_counter), 0, 240, NULL, "",
	  "0: SYNC without data; 2..240: SYNC carries a counter 1..this" },
	{ "velocity_filter_ms", T_DOUBLE, OFF(velocity_filter_ms), 0, 1000, NULL, "ms",
	  "time constant of the low pass on the differentiated position; 0: raw difference" },
	{ "velocity_period_ms", T_DOUBLE, OFF(velocity_period_ms), 0, 100, NULL, "ms",
	  "0: differentiate over the SYNC send times (a real rig); 0.01..100: this much time per "
	  "SYNC (pamrig-emu with a fixed --period-ms)" },
	{ "p_atm", T_DOUBLE, OFF(p_atm_Pa), 5.0e4, 1.2e5, NULL, "Pa",
	  "atmospheric pressure for a gauge sensor (the plant's p_A)" },
	{ "lever_K", T_DOUBLE, OFF(lever_K), 0.01, 100, NULL, "",
	  "lever X_M = K x, to convert an arm position sensor to contraction" },
	{ "do_bytes", T_UINT, OFF(do_bytes), 1, 8, NULL, "bytes", "RPDO1 length (digital outputs / 8)" },
	{ "di_bytes", T_UINT, OFF(di_bytes), 1, 8, NULL, "bytes", "TPDO1 length (digital inputs / 8)" },
	{ "ao_channels", T_UINT, OFF(ao_channels), 1, 4, NULL, "", "RPDO2 int16 channels" },
	{ "ai_channels", T_UINT, OFF(ai_channels), 1, 4, NULL, "", "TPDO2 int16 channels" },
	{ "bit_fill", T_INT, OFF(bit_fill), 0, 63, NULL, "", "RPDO1 bit: fill (supply) valve" },
	{ "bit_exhaust", T_INT, OFF(bit_exhaust), 0, 63, NULL, "", "RPDO1 bit: exhaust valve" },
	{ "bit_damper", T_INT, OFF(bit_damper), 0, 63, NULL, "", "RPDO1 bit: hydraulic damper" },
	{ "bit_prop", T_INT, OFF(bit_prop), -1, 63, NULL, "",
	  "RPDO1 bit: proportional valve enable (set point in RPDO2); -1: none" },
	{ "in_bit_lower_stop", T_INT, OFF(in_bit_lower_stop), -1, 63, NULL, "",
	  "TPDO1 bit: arm on its lower stop; -1: none" },
	{ "in_bit_upper_stop", T_INT, OFF(in_bit_upper_stop), -1, 63, NULL, "",
	  "TPDO1 bit: muscle at its contraction limit; -1: none" },
	{ "in_bit_damper", T_INT, OFF(in_bit_damper), -1, 63, NULL, "",
	  "TPDO1 bit: damper engaged (feedback); -1: none" },
	{ "pressure_channel", T_UINT, OFF(pressure.channel), 0, 3, NULL, "",
	  "TPDO2 channel of the bladder pressure sensor" },
	{ "pressure_raw_min", T_INT, OFF(pressure.raw_min), -32768, 32767, NULL, "",
	  "raw reading at pressure_value_min" },
	{ "pressure_raw_max", T_INT, OFF(pressure.raw_max), -32768, 32767, NULL, "",
	  "raw reading at pressure_value_max" },
	{ "pressure_value_min", T_DOUBLE, OFF(pressure.value_min), -1e7, 1e7, NULL, "pressure_unit",
	  "pressure at pressure_raw_min" },
	{ "pressure_value_max", T_DOUBLE, OFF(pressure.value_max), -1e7, 1e7, NULL, "pressure_unit",
	  "pressure at pressure_raw_max" },
	{ "pressure_unit", T_ENUM, OFF(pressure.unit), 0, 3, pressure_units, "",
	  "unit of pressure_value_min/max" },
	{ "pressure_reference", T_ENUM, OFF(pressure.reference), 0, 1, pressure_refs, "",
	  "the sensor reads gauge or absolute pressure" },
	{ "position_channel", T_UINT, OFF(position.channel), 0, 3, NULL, "",
	  "TPDO2 channel of the position transducer" },
	{ "position_raw_min", T_INT, OFF(position.raw_min), -32768, 32767, NULL, "",
	  "raw reading at position_value_min" },
	{ "position_raw_max", T_INT, OFF(position.raw_max), -32768, 32767, NULL, "",
	  "raw reading at position_value_max" },
	{ "position_value_min", T_DOUBLE, OFF(position.value_min), -1e4, 1e4, NULL, "position_unit",
	  "position at position_raw_min" },
	{ "position_value_max", T_DOUBLE, OFF(position.value_max), -1e4, 1e4, NULL, "position_unit",
	  "position at position_raw_max" },
	{ "position_unit", T_ENUM, OFF(position.unit), 0, 1, length_units, "",
	  "unit of position_value_min/max" },
	{ "position_quantity", T_ENUM, OFF(position.reference), 0, 1, quantities, "",
	  "the transducer measures muscle contraction x or arm position X_M = K x" },
	{ "prop_channel", T_UINT, OFF(prop_channel), 0, 3, NULL, "",
	  "RPDO2 channel of the proportional valve set point" },
	{ "prop_raw_min", T_INT, OFF(prop_raw_min), -32768, 32767, NULL, "",
	  "raw output at u = -1 (full exhaust)" },
	{ "prop_raw_max", T_INT, OFF(prop_raw_max), -32768, 32767, NULL, "",
	  "raw output at u = +1 (full supply)" },
};

#define N_KEYS (sizeof keys / sizeof keys[0])

static const struct key_def *key_find(const char *key)
{
	for (size_t i = 0; i < N_KEYS; i++)
		if (!strcmp(keys[i].key, key))
			return &keys[i];
	return NULL;
}

static int parse_number(const struct key_def *k, const char *value, double *out, char *msg,
			size_t msglen)
{
	char *end;
	errno = 0;
	double v;
	if (k->type == T_DOUBLE) {
		v = strtod(value, &end);
	} else {
		/* decimal, or hex with 0x (no octal surprise for "010") */
		const char *q = value + (value[0] == '-' || value[0] == '+');
		int base = (q[0] == '0' && (q[1] == 'x' || q[1] == 'X')) ? 16 : 10;
		long long l = strtoll(value, &end, base);
		v = (double)l;
	}
	while (end && (*end == ' ' || *end == '\t'))
		end++;
	if (end == value || *end != '\0' || errno == ERANGE || !isfinite(v)) {
		snprintf(msg, msglen, "[can] %s = \"%s\": not a%s number", k->key, value,
			 k->type == T_DOUBLE ? "" : "n integer");
		return -1;
	}
	if (v < k->lo || v > k->hi) {
		snprintf(msg, msglen, "[can] %s = %s: must be %g..%g%s%s", k->key, value, k->lo,
			 k->hi, *k->unit ? " " : "", k->unit);
		return -1;
	}
	*out = v;
	return 0;
}

static int set_str(const struct key_def *k, char *p, const char *value, char *msg,
		   size_t msglen)
{
	size_t n = strlen(value);
	if (n < (size_t)k->lo || n > (size_t)k->hi || strpbrk(value, " \t/")) {
		snprintf(msg, msglen, "[can] %s = \"%s\": must be 1..%d characters, no blank or /",
			 k->key, value, (int)k->hi);
		return -1;
	}
	memcpy(p, value, n + 1);
	return 0;
}

static int set_bool(const struct key_def *k, char *p, const char *value, char *msg,
		    size_t msglen)
{
	if (!strcmp(value, "true") || !strcmp(value, "1") || !strcmp(value, "yes") ||
	    !strcmp(value, "on"))
		*(bool *)p = true;
	else if (!strcmp(value, "false") || !strcmp(value, "0") || !strcmp(value, "no") ||
		 !strcmp(value, "off"))
		*(bool *)p = false;
	else {
		snprintf(msg, msglen, "[can] %s = \"%s\": must be true or false", k->key, value);
		return -1;
	}
	return 0;
}

static int set_enum(const struct key_def *k, char *p, const char *value, char *msg,
		    size_t msglen)
{
	for (int i = 0; k->names[i]; i++)
		if (!strcmp(value, k->names[i])) {
			/* rx_all is a bool in the struct, an enum (node, all) in the file */
			if (k->off == OFF(rx_all))
				*(bool *)p = i == 1;
			else
				*(int *)p = i;
			return 0;
		}
	char list[96] = "";
	for (int i = 0; k->names[i]; i++) {
		strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
		strncat(list, k->names[i], sizeof list - strlen(list) - 1);
	}
	snprintf(msg, msglen, "[can] %s = \"%s\": must be one of %s", k->key, value, list);
	return -1;
}

static int set_uint(const struct key_def *k, char *p, const char *value, char *msg,
		    size_t msglen)
{
	double v;
	if (parse_number(k, value, &v, msg, msglen))
		return -1;
	if (k->off == OFF(sync_counter) && v == 1) {
		snprintf(msg, msglen, "[can] sync_counter = 1: must be 0 (none) or 2..240 "
			 "(CiA 301 reserves 1)");
		return -1;
	}
	*(unsigned *)p = (unsigned)v;
	return 0;
}

static int set_int(const struct key_def *k, char *p, const char *value, char *msg,
		   size_t msglen)
{
	double v;
	if (parse_number(k, value, &v, msg, msglen))
		return -1;
	if (k->off == OFF(pressure.raw_min) || k->off == OFF(pressure.raw_max) ||
	    k->off == OFF(position.raw_min) || k->off == OFF(position.raw_max) ||
	    k->off == OFF(prop_raw_min) || k->off == OFF(prop_raw_max))
		*(int32_t *)p = (int32_t)v;
	else
		*(int *)p = (int)v;
	return 0;
}

static int set_double(const struct key_def *k, char *p, const char *value, char *msg,
		      size_t msglen)
{
	double v;
	if (parse_number(k, value, &v, msg, msglen))
		return -1;
	if (k->off == OFF(velocity_period_ms) && v > 0 && v < 0.01) {
		/* dx / (seq steps x this) overflows to inf for a tiny period */
		snprintf(msg, msglen, "[can] velocity_period_ms = %s: must be 0 (SYNC times) "
			 "or 0.01..100 ms", value);
		return -1;
	}
	*(double *)p = v;
	return 0;
}

int pam_can_config_set(struct pam_can_config *cfg, const char *key, const char *value,
		       char *msg, size_t msglen)
{
	const struct key_def *k = key_find(key);
	if (!k) {
		snprintf(msg, msglen, "[can] unknown key \"%s\" (pamhild --describe-config lists them)",
			 key);
		return -1;
	}
	char *p = (char *)cfg + k->off;
	switch (k->type) {
	case T_STR: return set_str(k, p, value, msg, msglen);
	case T_BOOL: return set_bool(k, p, value, msg, msglen);
	case T_ENUM: return set_enum(k, p, value, msg, msglen);
	case T_UINT: return set_uint(k, p, value, msg, msglen);
	case T_INT: return set_int(k, p, value, msg, msglen);
	case T_DOUBLE: return set_double(k, p, value, msg, msglen);
	}
	return -1;
}

static double pressure_unit_Pa(int unit)
{
	switch (unit) {
	case PAM_CAN_UNIT_KPA: return 1e3;
	case PAM_CAN_UNIT_MPA: return 1e6;
	case PAM_CAN_UNIT_BAR: return 1e5;
	default: return 1.0;
	}
}

static double length_unit_m(int unit)
{
	return unit == PAM_CAN_UNIT_MM ? 1e-3 : 1.0;
}

void pam_can_config_to_map(const struct pam_can_config *c, struct pam_co_map *m)
{
	pam_co_map_default(m, (uint8_t)c->node_id);
	m->do_bytes = (uint8_t)c->do_bytes;
	m->di_bytes = (uint8_t)c->di_bytes;
	m->ao_channels = (uint8_t)c->ao_channels;
	m->ai_channels = (uint8_t)c->ai_channels;
	m->bit_fill = (int8_t)c->bit_fill;
	m->bit_exhaust = (int8_t)c->bit_exhaust;
	m->bit_damper = (int8_t)c->bit_damper;
	m->bit_prop = (int8_t)c->bit_prop;
	m->in_bit_lower_stop = (int8_t)c->in_bit_lower_stop;
	m->in_bit_upper_stop = (int8_t)c->in_bit_upper_stop;
	m->in_bit_damper = (int8_t)c->in_bit_damper;
	m->prop_channel = (uint8_t)c->prop_channel;
	m->pressure_channel = (uint8_t)c->pressure.channel;
	m->position_channel = (uint8_t)c->position.channel;
	m->prop = (struct pam_co_scale){ c->prop_raw_min, c->prop_raw_max, -1.0, 1.0 };
	double pu = pressure_unit_Pa(c->pressure.unit), lu = length_unit_m(c->position.unit);
	m->pressure = (struct pam_co_scale){ c->pressure.raw_min, c->pressure.raw_max,
					     c->pressure.value_min * pu, c->pressure.value_max * pu };
	m->position = (struct pam_co_scale){ c->position.raw_min, c->position.raw_max,
					     c->position.value_min * lu, c->position.value_max * lu };
}

int pam_can_config_validate(const struct pam_can_config *c, char *msg, size_t msglen)
{
	struct pam_co_map m;
	if (c->iface[0] == '\0') {
		snprintf(msg, msglen, "[can] iface is empty: name the CAN interface");
		return -1;
	}
	if (c->heartbeat_timeout_ms <= c->heartbeat_period_ms) {
		snprintf(msg, msglen, "[can] heartbeat_timeout_ms = %u: must be > heartbeat_period_ms "
			 "= %u (CiA 301: consumer time above the producer time)",
			 c->heartbeat_timeout_ms, c->heartbeat_period_ms);
		return -1;
	}
	pam_can_config_to_map(c, &m);
	char inner[200];
	if (pam_co_map_check(&m, inner, sizeof inner)) {
		snprintf(msg, msglen, "[can] %s", inner);
		return -1;
	}
	return 0;
}

static void value_text(const struct pam_can_config *c, const struct key_def *k, char *buf,
		       size_t len)
{
	const char *p = (const char *)c + k->off;
	switch (k->type) {
	case T_STR: snprintf(buf, len, "%s", p); break;
	case T_BOOL: snprintf(buf, len, "%s", *(const bool *)p ? "true" : "false"); break;
	case T_ENUM: {
		int i = k->off == OFF(rx_all) ? *(const bool *)p : *(const int *)p;
		snprintf(buf, len, "%s", k->names[i]);
		break;
	}
	case T_UINT: snprintf(buf, len, "%u", *(const unsigned *)p); break;
	case T_INT:
		if (k->off == OFF(pressure.raw_min) || k->off == OFF(pressure.raw_max) ||
		    k->off == OFF(position.raw_min) || k->off == OFF(position.raw_max) ||
		    k->off == OFF(prop_raw_min) || k->off == OFF(prop_raw_max))
			snprintf(buf, len, "%d", (int)*(const int32_t *)p);
		else
			snprintf(buf, len, "%d", *(const int *)p);
		break;
	case T_DOUBLE: snprintf(buf, len, "%.10g", *(const double *)p); break;
	}
}

static void bound_text(const struct key_def *k, char *bounds, size_t len)
{
	if (k->type == T_ENUM) {
		bounds[0] = '\0';
		for (int j = 0; k->names[j]; j++) {
			strncat(bounds, j ? "|" : "", len - strlen(bounds) - 1);
			strncat(bounds, k->names[j], len - strlen(bounds) - 1);
		}
	} else if (k->type == T_BOOL) {
		snprintf(bounds, len, "true|false");
	} else if (k->type == T_STR) {
		snprintf(bounds, len, "1..%d chars", (int)k->hi);
	} else {
		snprintf(bounds, len, "%g..%g%s%s", k->lo, k->hi, *k->unit ? " " : "", k->unit);
	}
}

bool pam_can_config_key_info(size_t i, const struct pam_can_config *cfg,
			     struct pam_can_key_info *out)
{
	static const enum pam_can_key_type types[] = {
		[T_STR] = PAM_CAN_KEY_STRING, [T_UINT] = PAM_CAN_KEY_UINT, [T_INT] = PAM_CAN_KEY_INT,
		[T_DOUBLE] = PAM_CAN_KEY_DOUBLE, [T_BOOL] = PAM_CAN_KEY_BOOL, [T_ENUM] = PAM_CAN_KEY_ENUM,
	};
	if (i >= N_KEYS)
		return false;
	const struct key_def *k = &keys[i];
	memset(out, 0, sizeof *out);
	out->key = k->key;
	out->type = types[k->type];
	out->lo = k->lo;
	out->hi = k->hi;
	out->unit = k->unit;
	out->meaning = k->help;
	if (k->type == T_ENUM)
		bound_text(k, out->names, sizeof out->names);
	bound_text(k, out->bound, sizeof out->bound);
	value_text(cfg, k, out->value, sizeof out->value);
	return true;
}

void pam_can_config_describe(FILE *out)
{
	struct pam_can_config d;
	struct pam_can_key_info k;
	pam_can_config_default(&d);
	fprintf(out, "[can] keys (default; bounds; meaning):\n");
	for (size_t i = 0; pam_can_config_key_info(i, &d, &k); i++)
		fprintf(out, "  %-20s %-12s %-26s %s\n", k.key, k.value, k.bound, k.meaning);
}

void pam_can_config_write(const struct pam_can_config *c, FILE *out)
{
	fprintf(out, "[can]\n");
	for (size_t i = 0; i < N_KEYS; i++) {
		char v[64];
		value_text(c, &keys[i], v, sizeof v);
		fprintf(out, "%s = %s\n", keys[i].key, v);
	}
}

double pam_can_pressure_to_abs_Pa(const struct pam_can_config *c, double sensor_Pa)
{
	return c->pressure.reference == PAM_CAN_GAUGE ? sensor_Pa + c->p_atm_Pa : sensor_Pa;
}

double pam_can_pressure_from_abs_Pa(const struct pam_can_config *c, double p_abs_Pa)
{
	return c->pressure.reference == PAM_CAN_GAUGE ? p_abs_Pa - c->p_atm_Pa : p_abs_Pa;
}

double pam_can_position_to_contraction_m(const struct pam_can_config *c, double sensor_m)
{
	return c->position.reference == PAM_CAN_ARM ? sensor_m / c->lever_K : sensor_m;
}

double pam_can_position_from_contraction_m(const struct pam_can_config *c, double x_m)
{
	return c->position.reference == PAM_CAN_ARM ? x_m * c->lever_K : x_m;
}
