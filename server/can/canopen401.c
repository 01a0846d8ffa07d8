/* canopen401.c - the CiA 301 / CiA 401 frame codec of the rig (see
 * canopen401.h and docs/can.md). RT-SAFE: no allocation, no I/O, no clock;
 * every decoder validates id, format and length before it touches its output.
 */
#include "canopen401.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const char *pam_co_reject_name(int reason)
{
	if (reason < 0)
		reason = -reason;
	switch (reason) {
	case PAM_CO_OK: return "ok";
	case PAM_CO_REJECT_UNKNOWN_ID: return "unknown_id";
	case PAM_CO_REJECT_FORMAT: return "format";
	case PAM_CO_REJECT_LENGTH: return "length";
	case PAM_CO_REJECT_RANGE: return "range";
	case PAM_CO_REJECT_VALUE: return "value";
	default: return "invalid";
	}
}

const char *pam_co_state_name(int state)
{
	switch (state) {
	case PAM_CO_STATE_BOOTUP: return "boot-up";
	case PAM_CO_STATE_STOPPED: return "stopped";
	case PAM_CO_STATE_OPERATIONAL: return "operational";
	case PAM_CO_STATE_PREOP: return "pre-operational";
	default: return "unknown";
	}
}

void pam_co_map_default(struct pam_co_map *map, uint8_t node_id)
{
	memset(map, 0, sizeof *map);
	map->node_id = node_id;
	map->do_bytes = 1;
	map->di_bytes = 1;
	map->ao_channels = 1;
	map->ai_channels = 2;
	map->bit_fill = 0;
	map->bit_exhaust = 1;
	map->bit_damper = 2;
	map->bit_prop = 3;
	map->in_bit_lower_stop = 0;
	map->in_bit_upper_stop = 1;
	map->in_bit_damper = 2;
	map->prop_channel = 0;
	map->pressure_channel = 0;
	map->position_channel = 1;
	/* a 0..10 V proportional valve (5 V = closed) on a 0..32000 output */
	map->prop = (struct pam_co_scale){ 0, 32000, -1.0, 1.0 };
	/* 0..1 MPa gauge transmitter on 0..32000 */
	map->pressure = (struct pam_co_scale){ 0, 32000, 0.0, 1.0e6 };
	/* +-0.4 m contraction transducer on +-32000: a bias of either sign stays in span */
	map->position = (struct pam_co_scale){ -32000, 32000, -0.4, 0.4 };
}

static int scale_check(const struct pam_co_scale *s, const char *name, char *msg,
		       size_t msglen)
{
	if (s->raw_min < INT16_MIN || s->raw_min > INT16_MAX || s->raw_max < INT16_MIN ||
	    s->raw_max > INT16_MAX) {
		snprintf(msg, msglen, "%s raw span %d..%d: must lie within -32768..32767",
			 name, (int)s->raw_min, (int)s->raw_max);
		return -1;
	}
	if (s->raw_min == s->raw_max) {
		snprintf(msg, msglen, "%s raw_min = raw_max = %d: must differ", name,
			 (int)s->raw_min);
		return -1;
	}
	if (!isfinite(s->si_min) || !isfinite(s->si_max) || s->si_min == s->si_max) {
		snprintf(msg, msglen, "%s value span %g..%g: must be finite and distinct",
			 name, s->si_min, s->si_max);
		return -1;
	}
	return 0;
}

static int bit_check(int bit, int nbits, bool optional, const char *name, char *msg,
		     size_t msglen)
{
	if ((optional && bit == -1) || (bit >= 0 && bit < nbits))
		return 0;
	snprintf(msg, msglen, "%s = %d: must be 0..%d%s", name, bit, nbits - 1,
		 optional ? " or -1 (unused)" : "");
	return -1;
}

static int check_sizes(const struct pam_co_map *m, char *msg, size_t msglen)
{
	if (m->node_id < PAM_CO_NODE_MIN || m->node_id > PAM_CO_NODE_MAX) {
		snprintf(msg, msglen, "node_id = %u: must be 1..127", m->node_id);
		return -1;
	}
	if (m->do_bytes < 1 || m->do_bytes > PAM_CO_DIGITAL_BYTES_MAX) {
		snprintf(msg, msglen, "do_bytes = %u: must be 1..8", m->do_bytes);
		return -1;
	}
	if (m->di_bytes < 1 || m->di_bytes > PAM_CO_DIGITAL_BYTES_MAX) {
		snprintf(msg, msglen, "di_bytes = %u: must be 1..8", m->di_bytes);
		return -1;
	}
	if (m->ao_channels < 1 || m->ao_channels > PAM_CO_ANALOG_CHANNELS_MAX) {
		snprintf(msg, msglen, "ao_channels = %u: must be 1..4", m->ao_channels);
		return -1;
	}
	if (m->ai_channels < 1 || m->ai_channels > PAM_CO_ANALOG_CHANNELS_MAX) {
		snprintf(msg, msglen, "ai_channels = %u: must be 1..4", m->ai_channels);
		return -1;
	}
	return 0;
}

/* the first bit that two of bits[0..n) share, or -1 */
static int shared_bit(const int *bits, int n)
{
	for (int i = 0; i < n; i++)
		for (int j = i + 1; j < n; j++)
			if (bits[i] >= 0 && bits[i] == bits[j])
				return bits[i];
	return -1;
}

static int check_bits(const struct pam_co_map *m, char *msg, size_t msglen)
{
	int dob = 8 * m->do_bytes, dib = 8 * m->di_bytes;
	if (bit_check(m->bit_fill, dob, false, "bit_fill", msg, msglen) ||
	    bit_check(m->bit_exhaust, dob, false, "bit_exhaust", msg, msglen) ||
	    bit_check(m->bit_damper, dob, false, "bit_damper", msg, msglen) ||
	    bit_check(m->bit_prop, dob, true, "bit_prop", msg, msglen) ||
	    bit_check(m->in_bit_lower_stop, dib, true, "in_bit_lower_stop", msg, msglen) ||
	    bit_check(m->in_bit_upper_stop, dib, true, "in_bit_upper_stop", msg, msglen) ||
	    bit_check(m->in_bit_damper, dib, true, "in_bit_damper", msg, msglen))
		return -1;
	const int outs[4] = { m->bit_fill, m->bit_exhaust, m->bit_damper, m->bit_prop };
	int twice = shared_bit(outs, 4);
	if (twice >= 0) {
		snprintf(msg, msglen, "output bit %d is mapped twice (bit_fill, "
			 "bit_exhaust, bit_damper, bit_prop must differ)", twice);
		return -1;
	}
	const int ins[3] = { m->in_bit_lower_stop, m->in_bit_upper_stop, m->in_bit_damper };
	twice = shared_bit(ins, 3);
	if (twice >= 0) {
		snprintf(msg, msglen, "input bit %d is mapped twice (in_bit_* must "
			 "differ)", twice);
		return -1;
	}
	return 0;
}

static int check_channels(const struct pam_co_map *m, char *msg, size_t msglen)
{
	if (m->prop_channel >= m->ao_channels) {
		snprintf(msg, msglen, "prop_channel = %u: must be 0..%u (ao_channels - 1)",
			 m->prop_channel, m->ao_channels - 1u);
		return -1;
	}
	if (m->pressure_channel >= m->ai_channels || m->position_channel >= m->ai_channels) {
		snprintf(msg, msglen, "pressure_channel = %u, position_channel = %u: must be "
			 "0..%u (ai_channels - 1)", m->pressure_channel, m->position_channel,
			 m->ai_channels - 1u);
		return -1;
	}
	if (m->pressure_channel == m->position_channel) {
		snprintf(msg, msglen, "pressure_channel = position_channel = %u: must differ",
			 m->pressure_channel);
		return -1;
	}
	return 0;
}

static int check_scales(const struct pam_co_map *m, char *msg, size_t msglen)
{
	if (scale_check(&m->prop, "prop", msg, msglen) ||
	    scale_check(&m->pressure, "pressure", msg, msglen) ||
	    scale_check(&m->position, "position", msg, msglen))
		return -1;
	if (m->prop.si_min != -1.0 || m->prop.si_max != 1.0) {
		snprintf(msg, msglen, "prop value span %g..%g: must be -1..1 (u)",
			 m->prop.si_min, m->prop.si_max);
		return -1;
	}
	return 0;
}

int pam_co_map_check(const struct pam_co_map *m, char *msg, size_t msglen)
{
	if (check_sizes(m, msg, msglen) || check_bits(m, msg, msglen) ||
	    check_channels(m, msg, msglen) || check_scales(m, msg, msglen))
		return -1;
	return 0;
}

static int32_t span_lo(const struct pam_co_scale *s)
{
	return s->raw_min < s->raw_max ? s->raw_min : s->raw_max;
}

static int32_t span_hi(const struct pam_co_scale *s)
{
	return s->raw_min < s->raw_max ? s->raw_max : s->raw_min;
}

int pam_co_raw_to_si(const struct pam_co_scale *s, int32_t raw, double *si)
{
	if (raw < span_lo(s) || raw > span_hi(s))
		return -PAM_CO_REJECT_RANGE;
	*si = s->si_min + (double)(raw - s->raw_min) * (s->si_max - s->si_min) /
			  (double)(s->raw_max - s->raw_min);
	return 0;
}

static double si_to_raw_real(const struct pam_co_scale *s, double si)
{
	return (double)s->raw_min + (si - s->si_min) * (double)(s->raw_max - s->raw_min) /
					    (s->si_max - s->si_min);
}

int pam_co_si_to_raw(const struct pam_co_scale *s, double si, int16_t *raw)
{
	if (!isfinite(si))
		return -PAM_CO_REJECT_RANGE;
	double r = nearbyint(si_to_raw_real(s, si));
	if (r < span_lo(s) || r > span_hi(s))
		return -PAM_CO_REJECT_RANGE;
	*raw = (int16_t)r;
	return 0;
}

int pam_co_si_to_raw_saturate(const struct pam_co_scale *s, double si, int16_t *raw)
{
	if (isnan(si)) {
		*raw = (int16_t)s->raw_min;
		return 1;
	}
	double r = si_to_raw_real(s, si); /* +-inf stays +-inf and clamps below */
	if (r < span_lo(s)) {
		*raw = (int16_t)span_lo(s);
		return 1;
	}
	if (r > span_hi(s)) {
		*raw = (int16_t)span_hi(s);
		return 1;
	}
	r = nearbyint(r);
	*raw = (int16_t)r;
	return 0;
}

/* ---- frames ---- */

static void frame_clear(struct canfd_frame *f, canid_t id, uint8_t len)
{
	memset(f, 0, sizeof *f);
	f->can_id = id;
	f->len = len;
}

static uint64_t bits_get(const uint8_t *d, unsigned nbytes)
{
	uint64_t v = 0;
	for (unsigned i = 0; i < nbytes; i++)
		v |= (uint64_t)d[i] << (8 * i);
	return v;
}

static void bits_put(uint8_t *d, unsigned nbytes, uint64_t v)
{
	for (unsigned i = 0; i < nbytes; i++)
		d[i] = (uint8_t)(v >> (8 * i));
}

static bool bit_is_set(uint64_t v, int bit)
{
	return bit >= 0 && (v >> bit) & 1u;
}

static uint64_t bit_mask(int bit)
{
	return bit >= 0 ? (uint64_t)1 << bit : 0;
}

static int16_t i16_get(const uint8_t *d)
{
	return (int16_t)(uint16_t)(d[0] | (uint16_t)d[1] << 8);
}

static void i16_put(uint8_t *d, int16_t v)
{
	d[0] = (uint8_t)((uint16_t)v & 0xFF);
	d[1] = (uint8_t)((uint16_t)v >> 8);
}

enum pam_co_kind pam_co_classify(const struct pam_co_map *map, canid_t can_id)
{
	if (can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG))
		return PAM_CO_KIND_UNKNOWN;
	canid_t id = can_id & CAN_SFF_MASK;
	canid_t n = map->node_id;
	if (id == PAM_CO_ID_NMT)
		return PAM_CO_KIND_NMT;
	if (id == PAM_CO_ID_SYNC)
		return PAM_CO_KIND_SYNC;
	if (id == PAM_CO_FC_EMCY + n)
		return PAM_CO_KIND_EMCY;
	if (id == PAM_CO_FC_TPDO1 + n)
		return PAM_CO_KIND_TPDO1;
	if (id == PAM_CO_FC_RPDO1 + n)
		return PAM_CO_KIND_RPDO1;
	if (id == PAM_CO_FC_TPDO2 + n)
		return PAM_CO_KIND_TPDO2;
	if (id == PAM_CO_FC_RPDO2 + n)
		return PAM_CO_KIND_RPDO2;
	if (id == PAM_CO_FC_HEARTBEAT + n)
		return PAM_CO_KIND_HEARTBEAT;
	return PAM_CO_KIND_UNKNOWN;
}

static bool state_is_valid(uint8_t s)
{
	return s == PAM_CO_STATE_BOOTUP || s == PAM_CO_STATE_STOPPED ||
	       s == PAM_CO_STATE_OPERATIONAL || s == PAM_CO_STATE_PREOP;
}

static bool nmt_command_is_valid(uint8_t c)
{
	return c == PAM_CO_NMT_START || c == PAM_CO_NMT_STOP || c == PAM_CO_NMT_PREOP ||
	       c == PAM_CO_NMT_RESET_NODE || c == PAM_CO_NMT_RESET_COMM;
}

int pam_co_parse(const struct pam_co_map *map, const struct canfd_frame *f,
		 struct pam_co_msg *out)
{
	if (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG))
		return -PAM_CO_REJECT_FORMAT;
	enum pam_co_kind kind = pam_co_classify(map, f->can_id);
	struct pam_co_msg m = { .kind = kind };
	switch (kind) {
	case PAM_CO_KIND_UNKNOWN:
		return -PAM_CO_REJECT_UNKNOWN_ID;
	case PAM_CO_KIND_NMT:
		if (f->len != 2)
			return -PAM_CO_REJECT_LENGTH;
		if (!nmt_command_is_valid(f->data[0]) || f->data[1] > PAM_CO_NODE_MAX)
			return -PAM_CO_REJECT_VALUE;
		m.u.nmt.command = f->data[0];
		m.u.nmt.node = f->data[1];
		break;
	case PAM_CO_KIND_SYNC:
		if (f->len > 1)
			return -PAM_CO_REJECT_LENGTH;
		m.u.sync_counter = 0;
		if (f->len == 1) {
			if (f->data[0] < 1 || f->data[0] > PAM_CO_SYNC_COUNTER_MAX)
				return -PAM_CO_REJECT_VALUE;
			m.u.sync_counter = f->data[0];
		}
		break;
	case PAM_CO_KIND_EMCY:
		if (f->len != PAM_CO_EMCY_LEN)
			return -PAM_CO_REJECT_LENGTH;
		m.u.emcy.code = (uint16_t)(f->data[0] | (uint16_t)f->data[1] << 8);
		m.u.emcy.error_register = f->data[2];
		memcpy(m.u.emcy.vendor, f->data + 3, 5);
		break;
	case PAM_CO_KIND_HEARTBEAT:
		if (f->len != 1)
			return -PAM_CO_REJECT_LENGTH;
		if (!state_is_valid(f->data[0]))
			return -PAM_CO_REJECT_VALUE;
		m.u.state = f->data[0];
		break;
	case PAM_CO_KIND_TPDO1:
	case PAM_CO_KIND_RPDO1: {
		unsigned n = kind == PAM_CO_KIND_TPDO1 ? map->di_bytes : map->do_bytes;
		if (f->len != n)
			return -PAM_CO_REJECT_LENGTH;
		m.u.digital = bits_get(f->data, n);
		break;
	}
	case PAM_CO_KIND_TPDO2:
	case PAM_CO_KIND_RPDO2: {
		unsigned n = kind == PAM_CO_KIND_TPDO2 ? map->ai_channels : map->ao_channels;
		if (f->len != 2 * n)
			return -PAM_CO_REJECT_LENGTH;
		for (unsigned i = 0; i < n; i++)
			m.u.raw[i] = i16_get(f->data + 2 * i);
		break;
	}
	}
	*out = m;
	return 0;
}

void pam_co_encode_nmt(struct canfd_frame *f, uint8_t command, uint8_t node)
{
	frame_clear(f, PAM_CO_ID_NMT, 2);
	f->data[0] = command;
	f->data[1] = node;
}

void pam_co_encode_sync(struct canfd_frame *f, uint8_t counter)
{
	frame_clear(f, PAM_CO_ID_SYNC, counter ? 1 : 0);
	f->data[0] = counter;
}

void pam_co_encode_heartbeat(const struct pam_co_map *map, struct canfd_frame *f,
			     uint8_t state)
{
	frame_clear(f, PAM_CO_FC_HEARTBEAT + map->node_id, 1);
	f->data[0] = state;
}

void pam_co_encode_emcy(const struct pam_co_map *map, struct canfd_frame *f,
			const struct pam_co_emcy *e)
{
	frame_clear(f, PAM_CO_FC_EMCY + map->node_id, PAM_CO_EMCY_LEN);
	f->data[0] = (uint8_t)(e->code & 0xFF);
	f->data[1] = (uint8_t)(e->code >> 8);
	f->data[2] = e->error_register;
	memcpy(f->data + 3, e->vendor, 5);
}

int pam_co_encode_rpdo1(const struct pam_co_map *map, struct canfd_frame *f,
			const struct pam_co_outputs *o)
{
	uint64_t v = 0;
	switch (o->valve) {
	case PAM_CO_VALVE_EXHAUST: v = bit_mask(map->bit_exhaust); break;
	case PAM_CO_VALVE_HOLD: v = 0; break;
	case PAM_CO_VALVE_FILL: v = bit_mask(map->bit_fill); break;
	case PAM_CO_VALVE_PROPORTIONAL:
		if (map->bit_prop < 0)
			return -PAM_CO_REJECT_VALUE;
		v = bit_mask(map->bit_prop);
		break;
	default: return -PAM_CO_REJECT_VALUE;
	}
	if (o->damper)
		v |= bit_mask(map->bit_damper);
	frame_clear(f, PAM_CO_FC_RPDO1 + map->node_id, map->do_bytes);
	bits_put(f->data, map->do_bytes, v);
	return 0;
}

int pam_co_encode_rpdo2(const struct pam_co_map *map, struct canfd_frame *f,
			const struct pam_co_outputs *o)
{
	int16_t raw;
	if (!(o->u >= -1.0 && o->u <= 1.0))
		return -PAM_CO_REJECT_RANGE;
	int rc = pam_co_si_to_raw(&map->prop, o->u, &raw);
	if (rc)
		return rc;
	frame_clear(f, PAM_CO_FC_RPDO2 + map->node_id, (uint8_t)(2 * map->ao_channels));
	i16_put(f->data + 2 * map->prop_channel, raw);
	return 0;
}

int pam_co_decode_tpdo1(const struct pam_co_map *map, const struct canfd_frame *f,
			struct pam_co_inputs *in)
{
	struct pam_co_msg m;
	int rc = pam_co_parse(map, f, &m);
	if (rc)
		return rc;
	if (m.kind != PAM_CO_KIND_TPDO1)
		return -PAM_CO_REJECT_UNKNOWN_ID;
	in->digital = m.u.digital;
	in->lower_stop = bit_is_set(m.u.digital, map->in_bit_lower_stop);
	in->upper_stop = bit_is_set(m.u.digital, map->in_bit_upper_stop);
	in->damper = bit_is_set(m.u.digital, map->in_bit_damper);
	return 0;
}

int pam_co_decode_tpdo2(const struct pam_co_map *map, const struct canfd_frame *f,
			struct pam_co_inputs *in)
{
	struct pam_co_msg m;
	int rc = pam_co_parse(map, f, &m);
	if (rc)
		return rc;
	if (m.kind != PAM_CO_KIND_TPDO2)
		return -PAM_CO_REJECT_UNKNOWN_ID;
	double p, x;
	rc = pam_co_raw_to_si(&map->pressure, m.u.raw[map->pressure_channel], &p);
	if (rc)
		return rc;
	rc = pam_co_raw_to_si(&map->position, m.u.raw[map->position_channel], &x);
	if (rc)
		return rc;
	in->pressure_Pa = p;
	in->position_m = x;
	memcpy(in->raw, m.u.raw, sizeof in->raw);
	return 0;
}

int pam_co_decode_rpdo1(const struct pam_co_map *map, const struct canfd_frame *f,
			struct pam_co_outputs *o)
{
	struct pam_co_msg m;
	int rc = pam_co_parse(map, f, &m);
	if (rc)
		return rc;
	if (m.kind != PAM_CO_KIND_RPDO1)
		return -PAM_CO_REJECT_UNKNOWN_ID;
	bool fill = bit_is_set(m.u.digital, map->bit_fill);
	bool exhaust = bit_is_set(m.u.digital, map->bit_exhaust);
	bool prop = bit_is_set(m.u.digital, map->bit_prop);
	int valve;
	if (fill + exhaust + prop > 1)
		return -PAM_CO_REJECT_VALUE; /* contradictory: never drive both ports */
	else if (prop)
		valve = PAM_CO_VALVE_PROPORTIONAL;
	else if (fill)
		valve = PAM_CO_VALVE_FILL;
	else if (exhaust)
		valve = PAM_CO_VALVE_EXHAUST;
	else
		valve = PAM_CO_VALVE_HOLD;
	o->valve = valve;
	o->damper = bit_is_set(m.u.digital, map->bit_damper);
	return 0;
}

int pam_co_decode_rpdo2(const struct pam_co_map *map, const struct canfd_frame *f,
			struct pam_co_outputs *o)
{
	struct pam_co_msg m;
	int rc = pam_co_parse(map, f, &m);
	if (rc)
		return rc;
	if (m.kind != PAM_CO_KIND_RPDO2)
		return -PAM_CO_REJECT_UNKNOWN_ID;
	double u;
	rc = pam_co_raw_to_si(&map->prop, m.u.raw[map->prop_channel], &u);
	if (rc)
		return rc;
	o->u = u;
	return 0;
}

void pam_co_encode_tpdo1(const struct pam_co_map *map, struct canfd_frame *f,
			 const struct pam_co_inputs *in)
{
	uint64_t v = in->digital;
	if (in->lower_stop)
		v |= bit_mask(map->in_bit_lower_stop);
	if (in->upper_stop)
		v |= bit_mask(map->in_bit_upper_stop);
	if (in->damper)
		v |= bit_mask(map->in_bit_damper);
	frame_clear(f, PAM_CO_FC_TPDO1 + map->node_id, map->di_bytes);
	bits_put(f->data, map->di_bytes, v);
}

int pam_co_encode_tpdo2(const struct pam_co_map *map, struct canfd_frame *f,
			const struct pam_co_inputs *in)
{
	int16_t p, x;
	int sat = pam_co_si_to_raw_saturate(&map->pressure, in->pressure_Pa, &p);
	sat += pam_co_si_to_raw_saturate(&map->position, in->position_m, &x);
	frame_clear(f, PAM_CO_FC_TPDO2 + map->node_id, (uint8_t)(2 * map->ai_channels));
	i16_put(f->data + 2 * map->pressure_channel, p);
	i16_put(f->data + 2 * map->position_channel, x);
	return sat;
}
