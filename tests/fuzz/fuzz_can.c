/* fuzz_can.c - libFuzzer target: the rig's CAN input path without a socket.
 * Frames go to the CiA 401 codec (server/can/canopen401.c) and to a rig
 * master (server/can/rig_master.c) through pam_rig_master_handle_frame(),
 * with _update(), _build_tx() + _sync_sent() and advancing time in between,
 * like pamhild's RT loop does each period (docs/can.md).
 *
 * Input: a [can] config header, then operations until the bytes run out
 * (fuzz_bytes.h readers; docs/fuzzing.md has the layout):
 *   header  u8 n (& 7) key settings, each: u8 key index, value (u32 as an
 *           integer, a double, or a name index); u40 start time in ns.
 *           Keys go through pam_can_config_set(); an invalid result falls
 *           back to the defaults (the master must be created either way).
 *   op & 7  0 frame: u32 can_id (EFF/RTR/ERR flags too), u8 len, u8 flags
 *             (bit 7: CAN FD, len % 65, BRS/ESI kept; else classic, len % 9),
 *             data
 *           1 a well-formed node frame of kind (u8): heartbeat, TPDO1, TPDO2
 *             (raw int16s), EMCY, with fuzzed contents
 *           2 time += u16 << (op >> 3 & 15) ns (CLOCK_MONOTONIC never goes back)
 *           3 pam_rig_master_update()
 *           4 one period's tx: mode i8, u double, damper bit -> build_tx,
 *             then sync_sent (unless op bit 3: the SYNC was not sent)
 *           5 error frame: u32 class bits, 8 data bytes
 *           6 read the sample ring (at most op >> 3 samples)
 *           7 link down (op bit 3) or up
 *
 * Checked: counters add up (rejections by reason = total, every frame in
 * exactly one class); the measurement is finite and inside the configured
 * scaling span; heartbeat_lost, pdo_stale, bus_off, error_passive and ready
 * follow docs/can.md's rules; the tx frames decode on the node's side to the
 * command (or HOLD for a bad one), with an NMT start after a boot-up; the
 * codec ignores bytes past len and its encode/decode round trips; the sample
 * ring hands out consecutive seqs; nothing allocates after create.
 */
#include <math.h>
#include <sanitizer/allocator_interface.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "can_config.h"
#include "canopen401.h"
#include "fuzz_bytes.h"
#include "fuzz_check.h"
#include "rig_master.h"
#include "socketcan.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* ---- allocations on this thread while the master runs ---- */

static _Thread_local bool counting;
static _Thread_local unsigned long allocations;

static void on_malloc(const volatile void *p, size_t n)
{
	(void)p;
	(void)n;
	if (counting)
		allocations++;
}

static void on_free(const volatile void *p)
{
	(void)p;
}

static bool trace; /* PAMHIL_FUZZ_TRACE=1: one summary line per input (replay) */

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc;
	(void)argv;
	__sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
	trace = getenv("PAMHIL_FUZZ_TRACE") != NULL;
	return 0;
}

static void print_summary(const struct pam_rig_master *m)
{
	const struct pam_rig_status *st = pam_rig_master_status(m);
	const struct pam_rig_measurement *ms = pam_rig_master_measurement(m);
	const struct pam_rig_counters *c = &st->c;
	fprintf(stderr, "fuzz_can: node %u: %llu frames (hb %llu boot %llu tpdo1 %llu tpdo2 %llu "
		"emcy %llu err %llu unexpected %llu rejected %llu: id %llu fmt %llu len %llu range %llu "
		"value %llu), %llu syncs, %llu NMT; state %s, lost %d stale %d bus_off %d passive %d "
		"ready %d; p %g Pa x %g m v %g m/s\n",
		pam_rig_master_config(m)->node_id, (unsigned long long)c->rx_frames,
		(unsigned long long)c->heartbeats, (unsigned long long)c->bootups,
		(unsigned long long)c->tpdo1, (unsigned long long)c->tpdo2, (unsigned long long)c->emcys,
		(unsigned long long)c->error_frames, (unsigned long long)c->rx_unexpected,
		(unsigned long long)c->rx_rejected_total, (unsigned long long)c->rx_rejected[1],
		(unsigned long long)c->rx_rejected[2], (unsigned long long)c->rx_rejected[3],
		(unsigned long long)c->rx_rejected[4], (unsigned long long)c->rx_rejected[5],
		(unsigned long long)c->syncs, (unsigned long long)c->nmt_starts,
		pam_co_state_name(st->node_state), st->heartbeat_lost, st->pdo_stale, st->bus_off,
		st->error_passive, st->ready, ms->p_Pa, ms->x_m, ms->v_m_s);
}

/* ---- the [can] keys the header may set ---- */

enum vkind { V_INT, V_DOUBLE, V_NAME };

static const struct {
	const char *key;
	enum vkind kind;
	const char *const names[5];
} keys[] = {
	{"node_id", V_INT, {0}},
	{"heartbeat_timeout_ms", V_INT, {0}},
	{"heartbeat_period_ms", V_INT, {0}},
	{"pdo_stale_syncs", V_INT, {0}},
	{"nmt_retry_ms", V_INT, {0}},
	{"sync_counter", V_INT, {0}},
	{"velocity_filter_ms", V_DOUBLE, {0}},
	{"velocity_period_ms", V_DOUBLE, {0}},
	{"p_atm", V_DOUBLE, {0}},
	{"lever_K", V_DOUBLE, {0}},
	{"do_bytes", V_INT, {0}},
	{"di_bytes", V_INT, {0}},
	{"ao_channels", V_INT, {0}},
	{"ai_channels", V_INT, {0}},
	{"bit_fill", V_INT, {0}},
	{"bit_exhaust", V_INT, {0}},
	{"bit_damper", V_INT, {0}},
	{"bit_prop", V_INT, {0}},
	{"in_bit_lower_stop", V_INT, {0}},
	{"in_bit_upper_stop", V_INT, {0}},
	{"in_bit_damper", V_INT, {0}},
	{"pressure_channel", V_INT, {0}},
	{"pressure_raw_min", V_INT, {0}},
	{"pressure_raw_max", V_INT, {0}},
	{"pressure_value_min", V_DOUBLE, {0}},
	{"pressure_value_max", V_DOUBLE, {0}},
	{"pressure_unit", V_NAME, {"Pa", "kPa", "MPa", "bar", "psi"}},
	{"pressure_reference", V_NAME, {"gauge", "absolute", "x"}},
	{"position_channel", V_INT, {0}},
	{"position_raw_min", V_INT, {0}},
	{"position_raw_max", V_INT, {0}},
	{"position_value_min", V_DOUBLE, {0}},
	{"position_value_max", V_DOUBLE, {0}},
	{"position_unit", V_NAME, {"m", "mm", "in"}},
	{"position_quantity", V_NAME, {"contraction", "arm", "x"}},
	{"prop_channel", V_INT, {0}},
	{"prop_raw_min", V_INT, {0}},
	{"prop_raw_max", V_INT, {0}},
	{"fd", V_NAME, {"false", "true", "2"}},
	{"rx_filter", V_NAME, {"node", "all", "x"}},
};
#define N_KEYS (sizeof keys / sizeof keys[0])

static void read_config(struct fuzz_bytes *in, struct pam_can_config *cfg)
{
	pam_can_config_default(cfg);
	struct pam_can_config c = *cfg;
	unsigned n = fb_u8(in) & 7;
	for (unsigned i = 0; i < n; i++) {
		unsigned k = fb_u8(in) % N_KEYS;
		char value[64], msg[256];
		switch (keys[k].kind) {
		case V_INT:
			snprintf(value, sizeof value, "%d", (int32_t)fb_u32(in));
			break;
		case V_DOUBLE:
			snprintf(value, sizeof value, "%.17g", fb_double(in, 1.0));
			break;
		case V_NAME: {
			unsigned j = fb_u8(in) % 5;
			while (j && keys[k].names[j] == NULL)
				j--;
			snprintf(value, sizeof value, "%s", keys[k].names[j]);
			break;
		}
		}
		struct pam_can_config before = c;
		memset(msg, 0x5a, sizeof msg);
		if (pam_can_config_set(&c, keys[k].key, value, msg, sizeof msg) != 0) {
			FUZZ_CHECK(memcmp(&c, &before, sizeof c) == 0, "[can] %s = %s: rejected but changed",
				   keys[k].key, value);
			FUZZ_CHECK(fuzz_msg_is_one_line(msg, sizeof msg) && strstr(msg, keys[k].key),
				   "[can] %s = %s: message '%.*s'", keys[k].key, value, (int)sizeof msg, msg);
		}
	}
	char msg[256];
	if (pam_can_config_validate(&c, msg, sizeof msg) == 0)
		*cfg = c;
	else
		FUZZ_CHECK(fuzz_msg_is_one_line(msg, sizeof msg) && strncmp(msg, "[can] ", 6) == 0,
			   "validate message '%.*s'", (int)sizeof msg, msg);
}

/* ---- what the harness knows independently of the master ---- */

struct expect {
	int64_t now, start;
	bool started;
	bool heard;              /* a heartbeat was accepted */
	int64_t last_heartbeat;
	uint64_t frames;
	uint32_t syncs_since_tpdo2;
	uint64_t tpdo2_seen;
	uint64_t heartbeats_seen;
	bool bootup_pending;     /* a boot-up heartbeat since the last tx */
	bool bus_off, passive, link_down;
	uint64_t cursor;         /* sample ring */
	double p_lo, p_hi, x_lo, x_hi; /* plant quantities the scaling spans */
};

static void span_of(double a, double b, double scale, double *lo, double *hi)
{
	*lo = fmin(a, b) * scale;
	*hi = fmax(a, b) * scale;
}

static void expect_init(struct expect *e, const struct pam_can_config *c, int64_t t0)
{
	memset(e, 0, sizeof *e);
	e->now = t0;
	static const double p_unit[] = {1.0, 1e3, 1e6, 1e5};
	double pu = p_unit[c->pressure.unit], lu = c->position.unit == PAM_CAN_UNIT_MM ? 1e-3 : 1.0;
	span_of(c->pressure.value_min, c->pressure.value_max, pu, &e->p_lo, &e->p_hi);
	if (c->pressure.reference == PAM_CAN_GAUGE) {
		e->p_lo += c->p_atm_Pa;
		e->p_hi += c->p_atm_Pa;
	}
	span_of(c->position.value_min, c->position.value_max, lu, &e->x_lo, &e->x_hi);
	if (c->position.reference == PAM_CAN_ARM) {
		e->x_lo /= c->lever_K;
		e->x_hi /= c->lever_K;
	}
}

static bool within(double v, double lo, double hi)
{
	double slack = 1e-9 * fmax(fabs(lo), fabs(hi)); /* the scaling's rounding */
	return isfinite(v) && v >= lo - slack && v <= hi + slack;
}

static void check_counters(const struct pam_rig_status *st, const struct expect *e)
{
	const struct pam_rig_counters *c = &st->c;
	uint64_t sum = 0;
	for (int r = 0; r < PAM_CO_REJECT_COUNT; r++)
		sum += c->rx_rejected[r];
	FUZZ_CHECK(sum == c->rx_rejected_total, "rejected by reason %llu, total %llu",
		   (unsigned long long)sum, (unsigned long long)c->rx_rejected_total);
	FUZZ_CHECK(c->rx_rejected[PAM_CO_OK] == 0, "rejections counted as 'ok'");
	FUZZ_CHECK(c->rx_frames == e->frames, "rx_frames %llu, fed %llu",
		   (unsigned long long)c->rx_frames, (unsigned long long)e->frames);
	uint64_t classes = c->error_frames + c->rx_rejected_total + c->heartbeats + c->tpdo1 +
			   c->tpdo2 + c->emcys + c->rx_unexpected;
	FUZZ_CHECK(classes == c->rx_frames, "frames by class %llu, rx_frames %llu",
		   (unsigned long long)classes, (unsigned long long)c->rx_frames);
	FUZZ_CHECK(c->bootups <= c->heartbeats, "boot-ups %llu > heartbeats %llu",
		   (unsigned long long)c->bootups, (unsigned long long)c->heartbeats);
}

static void check_measurement(const struct pam_rig_master *m, const struct expect *e)
{
	const struct pam_rig_measurement *ms = pam_rig_master_measurement(m);
	const struct pam_rig_status *st = pam_rig_master_status(m);
	const struct pam_can_config *c = pam_rig_master_config(m);
	FUZZ_CHECK(ms->samples == st->c.tpdo2, "samples %llu, tpdo2 %llu",
		   (unsigned long long)ms->samples, (unsigned long long)st->c.tpdo2);
	FUZZ_CHECK(ms->valid == (ms->samples > 0), "valid %d after %llu samples", ms->valid,
		   (unsigned long long)ms->samples);
	if (!ms->valid)
		return;
	FUZZ_CHECK(within(ms->p_Pa, e->p_lo, e->p_hi), "p %.17g Pa outside [%g, %g]", ms->p_Pa,
		   e->p_lo, e->p_hi);
	FUZZ_CHECK(within(ms->x_m, e->x_lo, e->x_hi), "x %.17g m outside [%g, %g]", ms->x_m, e->x_lo,
		   e->x_hi);
	FUZZ_CHECK(ms->arm_m == c->lever_K * ms->x_m, "arm %g != K x", ms->arm_m);
	FUZZ_CHECK(isfinite(ms->v_m_s) && isfinite(ms->arm_v_m_s) && isfinite(ms->sample_t_s),
		   "velocity %g, arm %g, sample time %g (velocity_period_ms %g)", ms->v_m_s,
		   ms->arm_v_m_s, ms->sample_t_s, c->velocity_period_ms);
	FUZZ_CHECK(ms->di_valid == (st->c.tpdo1 > 0), "di_valid %d after %llu TPDO1", ms->di_valid,
		   (unsigned long long)st->c.tpdo1);
}

/* After pam_rig_master_update(): the flags of docs/can.md. */
static void check_status(const struct pam_rig_master *m, const struct expect *e)
{
	const struct pam_rig_status *st = pam_rig_master_status(m);
	const struct pam_can_config *c = pam_rig_master_config(m);
	int64_t ref = e->heard ? e->last_heartbeat : e->start;
	bool lost = e->now - ref > (int64_t)c->heartbeat_timeout_ms * 1000000;
	FUZZ_CHECK(st->heartbeat_lost == lost, "heartbeat_lost %d, %lld ns since %s", st->heartbeat_lost,
		   (long long)(e->now - ref), e->heard ? "the last heartbeat" : "the start");
	FUZZ_CHECK(st->syncs_since_tpdo2 == e->syncs_since_tpdo2, "syncs_since_tpdo2 %u, sent %u",
		   st->syncs_since_tpdo2, e->syncs_since_tpdo2);
	FUZZ_CHECK(st->pdo_stale == (e->syncs_since_tpdo2 >= c->pdo_stale_syncs),
		   "pdo_stale %d after %u SYNCs (limit %u)", st->pdo_stale, e->syncs_since_tpdo2,
		   c->pdo_stale_syncs);
	FUZZ_CHECK(st->bus_off == (e->bus_off || e->link_down), "bus_off %d (error frames %d, link %d)",
		   st->bus_off, e->bus_off, e->link_down);
	FUZZ_CHECK(st->error_passive == e->passive, "error_passive %d, expected %d",
		   st->error_passive, e->passive);
	enum pam_can_error_state es = st->bus_off ? PAM_CAN_BUS_OFF
				      : st->error_passive ? PAM_CAN_ERROR_PASSIVE
				      : st->error_warning ? PAM_CAN_ERROR_WARNING
							  : PAM_CAN_ERROR_ACTIVE;
	FUZZ_CHECK(st->error_state == es, "error_state %d, flags say %d", (int)st->error_state, (int)es);
	bool ready = st->node_state == PAM_CO_STATE_OPERATIONAL &&
		     pam_rig_master_measurement(m)->valid && !lost && !st->pdo_stale && !st->bus_off;
	FUZZ_CHECK(st->ready == ready, "ready %d, expected %d", st->ready, ready);
}

/* ---- the codec on one received frame ---- */

/* The member of its kind (the union's other bytes are padding). */
static bool same_msg(const struct pam_co_msg *a, const struct pam_co_msg *b)
{
	if (a->kind != b->kind)
		return false;
	switch (a->kind) {
	case PAM_CO_KIND_NMT:
		return a->u.nmt.command == b->u.nmt.command && a->u.nmt.node == b->u.nmt.node;
	case PAM_CO_KIND_SYNC: return a->u.sync_counter == b->u.sync_counter;
	case PAM_CO_KIND_EMCY:
		return a->u.emcy.code == b->u.emcy.code &&
		       a->u.emcy.error_register == b->u.emcy.error_register &&
		       !memcmp(a->u.emcy.vendor, b->u.emcy.vendor, sizeof a->u.emcy.vendor);
	case PAM_CO_KIND_HEARTBEAT: return a->u.state == b->u.state;
	case PAM_CO_KIND_TPDO1:
	case PAM_CO_KIND_RPDO1: return a->u.digital == b->u.digital;
	case PAM_CO_KIND_TPDO2:
	case PAM_CO_KIND_RPDO2: return !memcmp(a->u.raw, b->u.raw, sizeof a->u.raw);
	case PAM_CO_KIND_UNKNOWN: return true;
	}
	return false;
}

/* One raw step is well above the rounding of the SI values. */
static bool resolves(const struct pam_co_scale *s)
{
	double step = fabs(s->si_max - s->si_min) / fabs((double)s->raw_max - s->raw_min);
	return step > 1e3 * DBL_EPSILON * fmax(fabs(s->si_min), fabs(s->si_max));
}

static void check_codec(const struct pam_co_map *map, const struct canfd_frame *f)
{
	struct pam_co_msg a, b;
	memset(&a, 0, sizeof a);
	memset(&b, 0, sizeof b);
	int ra = pam_co_parse(map, f, &a);
	/* the same frame with every byte past len changed */
	struct canfd_frame g = *f;
	for (unsigned i = f->len; i < sizeof g.data; i++)
		g.data[i] = (uint8_t)~g.data[i];
	int rb = pam_co_parse(map, &g, &b);
	FUZZ_CHECK(ra == rb && (ra != 0 || same_msg(&a, &b)),
		   "pam_co_parse read past len %u (id 0x%x: %d / %d)", f->len, f->can_id, ra, rb);
	FUZZ_CHECK(ra <= 0 && ra > -PAM_CO_REJECT_COUNT, "pam_co_parse returned %d", ra);
	if (ra)
		return;
	struct canfd_frame h;
	switch (a.kind) {
	case PAM_CO_KIND_TPDO2: {
		struct pam_co_inputs in;
		memset(&in, 0, sizeof in);
		if (pam_co_decode_tpdo2(map, f, &in) != 0)
			return;
		/* raw -> SI -> raw (the emulator's saturating encoder; it may clamp
		 * an end of the span that rounding put a hair outside) */
		pam_co_encode_tpdo2(map, &h, &in);
		struct pam_co_inputs in2;
		FUZZ_CHECK(pam_co_decode_tpdo2(map, &h, &in2) == 0, "re-encoded TPDO2 rejected");
		if (!resolves(&map->pressure) || !resolves(&map->position))
			break; /* a calibration finer than a double can tell apart */
		FUZZ_CHECK(in2.raw[map->pressure_channel] == a.u.raw[map->pressure_channel] &&
				   in2.raw[map->position_channel] == a.u.raw[map->position_channel],
			   "TPDO2 raw %d %d -> SI %.17g %.17g -> %d %d (pressure %d..%d = %.17g..%.17g, "
			   "position %d..%d = %.17g..%.17g)", a.u.raw[map->pressure_channel],
			   a.u.raw[map->position_channel], in.pressure_Pa, in.position_m,
			   in2.raw[map->pressure_channel], in2.raw[map->position_channel],
			   map->pressure.raw_min, map->pressure.raw_max, map->pressure.si_min,
			   map->pressure.si_max, map->position.raw_min, map->position.raw_max,
			   map->position.si_min, map->position.si_max);
		break;
	}
	case PAM_CO_KIND_RPDO1: {
		struct pam_co_outputs o, o2;
		if (pam_co_decode_rpdo1(map, f, &o) != 0)
			return;
		FUZZ_CHECK(o.valve >= PAM_CO_VALVE_EXHAUST && o.valve <= PAM_CO_VALVE_PROPORTIONAL,
			   "RPDO1 decoded to valve %d", o.valve);
		FUZZ_CHECK(pam_co_encode_rpdo1(map, &h, &o) == 0, "decoded RPDO1 does not encode");
		FUZZ_CHECK(pam_co_decode_rpdo1(map, &h, &o2) == 0 && o2.valve == o.valve &&
				   o2.damper == o.damper,
			   "RPDO1 round trip: valve %d damper %d", o.valve, o.damper);
		break;
	}
	case PAM_CO_KIND_RPDO2: {
		struct pam_co_outputs o = {0}, o2 = {0};
		if (pam_co_decode_rpdo2(map, f, &o) != 0)
			return;
		FUZZ_CHECK(o.u >= -1.0 && o.u <= 1.0, "RPDO2 decoded to u = %g", o.u);
		FUZZ_CHECK(pam_co_encode_rpdo2(map, &h, &o) == 0 && pam_co_decode_rpdo2(map, &h, &o2) == 0 &&
				   o2.u == o.u,
			   "RPDO2 round trip: u %.17g -> %.17g", o.u, o2.u);
		break;
	}
	default:
		break;
	}
}

/* ---- one period's tx, decoded as the node would ---- */

static void check_tx(const struct pam_co_map *map, const struct pam_can_config *c,
		     const struct pam_rig_command *cmd, const struct canfd_frame *out, int n,
		     int bad, bool want_nmt)
{
	FUZZ_CHECK(n >= 3 && n <= PAM_RIG_TX_MAX, "build_tx gave %d frames", n);
	int i = 0;
	if (want_nmt)
		FUZZ_CHECK(out[0].can_id == PAM_CO_ID_NMT && out[0].data[0] == PAM_CO_NMT_START &&
				   out[0].data[1] == map->node_id,
			   "no NMT start after a boot-up");
	if (out[0].can_id == PAM_CO_ID_NMT)
		i = 1;
	FUZZ_CHECK(n == i + 3, "%d frames after %d NMT", n, i);
	bool u_ok = cmd->valve_u >= -1.0 && cmd->valve_u <= 1.0;
	bool mode_ok = cmd->valve_mode >= PAM_CO_VALVE_EXHAUST &&
		       cmd->valve_mode <= PAM_CO_VALVE_PROPORTIONAL &&
		       !(cmd->valve_mode == PAM_CO_VALVE_PROPORTIONAL && (map->bit_prop < 0 || !u_ok));
	FUZZ_CHECK((bad == 0) == (mode_ok && u_ok), "bad_command %d for mode %d u %g", bad,
		   cmd->valve_mode, cmd->valve_u);
	struct pam_co_outputs o = {0};
	FUZZ_CHECK(pam_co_decode_rpdo1(map, &out[i], &o) == 0, "the node refuses our RPDO1");
	FUZZ_CHECK(o.valve == (mode_ok ? cmd->valve_mode : PAM_CO_VALVE_HOLD) && o.damper == cmd->damper,
		   "RPDO1 says valve %d damper %d for mode %d damper %d", o.valve, o.damper,
		   cmd->valve_mode, cmd->damper);
	FUZZ_CHECK(pam_co_decode_rpdo2(map, &out[i + 1], &o) == 0, "the node refuses our RPDO2");
	double want_u = u_ok ? cmd->valve_u : 0.0;
	double step = 2.0 / fabs((double)map->prop.raw_max - map->prop.raw_min);
	FUZZ_CHECK(fabs(o.u - want_u) <= 0.5 * step + 1e-12, "RPDO2 says u = %g for %g", o.u, want_u);
	struct pam_co_msg s;
	FUZZ_CHECK(pam_co_parse(map, &out[i + 2], &s) == 0 && s.kind == PAM_CO_KIND_SYNC,
		   "last frame is no SYNC");
	if (c->sync_counter)
		FUZZ_CHECK(s.u.sync_counter >= 1 && s.u.sync_counter <= c->sync_counter,
			   "SYNC counter %u (overflow %u)", s.u.sync_counter, c->sync_counter);
	else
		FUZZ_CHECK(out[i + 2].len == 0, "SYNC with %u bytes without a counter", out[i + 2].len);
}

/* ---- frames from bytes ---- */

static void read_frame(struct fuzz_bytes *in, struct canfd_frame *f)
{
	memset(f, 0, sizeof *f);
	f->can_id = fb_u32(in);
	uint8_t len = fb_u8(in), flags = fb_u8(in);
	bool fd = flags & 0x80; /* else a classic frame */
	f->len = (uint8_t)(len % ((fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN) + 1));
	f->flags = fd ? (uint8_t)((flags & (CANFD_BRS | CANFD_ESI)) | CANFD_FDF) : 0;
	fb_take(in, f->data, f->len);
}

static void node_frame(struct fuzz_bytes *in, const struct pam_co_map *map, struct canfd_frame *f)
{
	uint8_t kind = fb_u8(in) % 4;
	memset(f, 0, sizeof *f);
	switch (kind) {
	case 0: {
		static const uint8_t states[] = {PAM_CO_STATE_BOOTUP, PAM_CO_STATE_STOPPED,
						 PAM_CO_STATE_OPERATIONAL, PAM_CO_STATE_PREOP};
		pam_co_encode_heartbeat(map, f, states[fb_u8(in) % 4]);
		break;
	}
	case 1: {
		struct pam_co_inputs i = {.digital = fb_u64(in)};
		pam_co_encode_tpdo1(map, f, &i);
		break;
	}
	case 2:
		f->can_id = PAM_CO_FC_TPDO2 + map->node_id;
		f->len = (uint8_t)(2 * map->ai_channels);
		fb_take(in, f->data, f->len);
		break;
	case 3: {
		struct pam_co_emcy e = {.code = fb_u16(in), .error_register = fb_u8(in)};
		fb_take(in, e.vendor, sizeof e.vendor);
		pam_co_encode_emcy(map, f, &e);
		break;
	}
	}
}

static void error_frame(struct fuzz_bytes *in, struct canfd_frame *f)
{
	memset(f, 0, sizeof *f);
	f->can_id = CAN_ERR_FLAG | (fb_u32(in) & CAN_ERR_MASK);
	f->len = CAN_ERR_DLC;
	fb_take(in, f->data, CAN_ERR_DLC);
}

/* What an accepted frame tells the harness (from the counters' deltas). */
static void feed(struct pam_rig_master *m, const struct canfd_frame *f, struct expect *e)
{
	const struct pam_rig_status *st = pam_rig_master_status(m);
	uint64_t hb = st->c.heartbeats, boots = st->c.bootups, tpdo2 = st->c.tpdo2;
	counting = true;
	pam_rig_master_handle_frame(m, f, e->now);
	counting = false;
	e->frames++;
	if (st->c.heartbeats != hb) {
		e->heard = true;
		e->last_heartbeat = e->now;
		/* boot-up: start it in the next tx; operational or stopped: leave it */
		if (st->c.bootups != boots)
			e->bootup_pending = true;
		else if (st->node_state == PAM_CO_STATE_OPERATIONAL ||
			 st->node_state == PAM_CO_STATE_STOPPED)
			e->bootup_pending = false;
	}
	if (st->c.tpdo2 != tpdo2)
		e->syncs_since_tpdo2 = 0;
	struct pam_can_error_info ei;
	if (pam_can_parse_error_frame(f, &ei) == 0) {
		if (ei.restarted) {
			e->bus_off = false;
			e->passive = false;
		}
		if (ei.active || ei.warning || ei.passive)
			e->passive = ei.passive;
		if (ei.bus_off)
			e->bus_off = true;
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct fuzz_bytes in = {data, size};
	struct pam_can_config cfg;
	read_config(&in, &cfg);
	int64_t t0 = (int64_t)(fb_u64(&in) & ((UINT64_C(1) << 40) - 1));

	struct pam_rig_master *m;
	char msg[256];
	FUZZ_CHECK(pam_rig_master_create(&cfg, &m, msg, sizeof msg) == 0, "create: %s", msg);
	if (trace)
		pam_can_config_write(&cfg, stderr);
	struct pam_co_map map;
	pam_can_config_to_map(&cfg, &map);
	struct expect e;
	expect_init(&e, &cfg, t0);
	allocations = 0;

	struct canfd_frame f, out[PAM_RIG_TX_MAX];
	struct pam_rig_sample ring[PAM_RIG_SAMPLE_RING + 1];
	unsigned ops = 0;
	while (fb_left(&in) && ops++ < 4096) {
		uint8_t op = fb_u8(&in);
		switch (op & 7) {
		case 0:
			read_frame(&in, &f);
			check_codec(&map, &f);
			feed(m, &f, &e);
			break;
		case 1:
			node_frame(&in, &map, &f);
			check_codec(&map, &f);
			feed(m, &f, &e);
			break;
		case 2:
			e.now += (int64_t)fb_u16(&in) << ((op >> 3) & 15);
			break;
		case 3:
			if (!e.started) {
				e.started = true;
				e.start = e.now;
				e.bootup_pending = true; /* the start queues an NMT start */
			}
			counting = true;
			pam_rig_master_update(m, e.now);
			counting = false;
			check_status(m, &e);
			break;
		case 4: {
			struct pam_rig_command cmd;
			cmd.valve_mode = (int8_t)fb_u8(&in);
			cmd.valve_u = fb_double(&in, 1.0);
			cmd.damper = fb_u8(&in) & 1;
			if (!e.started) {
				e.started = true;
				e.start = e.now;
				e.bootup_pending = true; /* the start queues an NMT start */
			}
			int bad = 0;
			counting = true;
			int n = pam_rig_master_build_tx(m, &cmd, e.now, out, &bad);
			counting = false;
			check_tx(&map, &cfg, &cmd, out, n, bad, e.bootup_pending);
			if (out[0].can_id == PAM_CO_ID_NMT)
				e.bootup_pending = false;
			if (!(op & 8)) {
				counting = true;
				pam_rig_master_sync_sent(m, e.now);
				counting = false;
				e.syncs_since_tpdo2++;
			}
			break;
		}
		case 5:
			error_frame(&in, &f);
			feed(m, &f, &e);
			break;
		case 6: {
			unsigned max = (op >> 3) % (PAM_RIG_SAMPLE_RING + 1);
			uint64_t before = e.cursor;
			counting = true;
			unsigned n = pam_rig_master_samples(m, &e.cursor, ring, max);
			counting = false;
			FUZZ_CHECK(n <= max, "%u samples for at most %u", n, max);
			for (unsigned i = 0; i < n; i++) {
				FUZZ_CHECK(ring[i].seq > before && (i == 0 || ring[i].seq == ring[i - 1].seq + 1),
					   "sample seq %llu after %llu", (unsigned long long)ring[i].seq,
					   (unsigned long long)(i ? ring[i - 1].seq : before));
				FUZZ_CHECK(within(ring[i].p_Pa, e.p_lo, e.p_hi) &&
						   within(ring[i].x_m, e.x_lo, e.x_hi) && isfinite(ring[i].v_m_s),
					   "sample %llu: p %g x %g v %g", (unsigned long long)ring[i].seq,
					   ring[i].p_Pa, ring[i].x_m, ring[i].v_m_s);
			}
			uint64_t newest = pam_rig_master_measurement(m)->samples;
			if (n)
				FUZZ_CHECK(e.cursor == ring[n - 1].seq && e.cursor <= newest, "cursor %llu",
					   (unsigned long long)e.cursor);
			if (max == PAM_RIG_SAMPLE_RING)
				FUZZ_CHECK(e.cursor == newest || (n == 0 && before >= newest),
					   "cursor %llu after reading all, newest %llu",
					   (unsigned long long)e.cursor, (unsigned long long)newest);
			break;
		}
		case 7:
			e.link_down = op & 8;
			counting = true;
			pam_rig_master_link(m, e.link_down);
			counting = false;
			break;
		}
		check_counters(pam_rig_master_status(m), &e);
		check_measurement(m, &e);
	}
	FUZZ_CHECK(allocations == 0, "the master allocated %lu times after create", allocations);
	if (trace)
		print_summary(m);
	pam_rig_master_destroy(m);
	return 0;
}
