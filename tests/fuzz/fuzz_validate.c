/* fuzz_validate.c - libFuzzer target: the validation of every DDS sample
 * pamhild takes (server/pamhild/validate.c) and the per-writer seq tracker, as the
 * comms thread (server/pamhild/comms.c) runs them.
 *
 * Input: 4 header bytes (the limits, within their config bounds: rig_id u16,
 * operator_force_max_N = f * 10000 / 255 N (f = 1: the default 200 N),
 * flags: bit 0 lockstep, bit 1 a command age bound of FUZZ_MAX_AGE_S at a
 * clock of FUZZ_NOW_NS, bit 2 a [log] record_dir set), then records until
 * the bytes run out, each a tag byte and its payload (fuzz_bytes.h readers):
 *   tag & 7 = 0..4  a sample built field by field (ValveCommand,
 *                   OperatorInput, Disturbance, StepRequest, ServerCommand);
 *                   doubles may be NaN, inf, huge, denormal, the bound +- 1 ulp;
 *                   ServerCommand.arg: u16 length + bytes, cut to string<256>
 *   tag & 7 = 5     forget writer (tag >> 3) in the valve (or, bit 7 of the
 *                   next byte, operator) tracker: the writer went away
 *   tag & 7 = 6     topic byte, u16 length, that many bytes of serialized CDR
 *                   (4-byte encapsulation header first) through Cyclone's own
 *                   normalizer and reader (dds_stream_normalize_data +
 *                   dds_stream_read, what a received sample goes through),
 *                   then validated like the others
 *   tag & 7 = 7     topic byte + a sample as for 0..4, serialized by Cyclone
 *                   and read back: the wire path must give the same sample
 *                   and the same verdict
 * ValveCommand and OperatorInput go through their whole step
 * (validate_valve_sample, validate_operator_sample: fields, age, seq) with
 * writer handle 0x1000 + (tag >> 3) (handles are never 0).
 *
 * Checked: an accepted sample is within every documented bound (rig, mode,
 * finite, |u| <= 1, |Q| <= bound, fault kind/channel/value, step periods,
 * command kind, RECORD_START's file name: 1..128 bytes of [A-Za-z0-9._+-], no
 * '/', no leading '.', no '..', ending in .csv or .mcap, only with a record_dir); a rejection has a REJECT_* cause with a
 * name and one NUL-terminated line naming the topic's field; strings out of
 * the deserializer are terminated within their bound; a command's step
 * gives its fields' verdict, refuses one older than the age bound as STALE
 * and leaves the tracker then; it accepts every newer seq, takes the last
 * seq again as a resend (not applied), and while at most SEQ_TRACK_WRITERS
 * writers are live refuses every older seq (OUT_OF_ORDER).
 */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "dds/dds.h"
#include "dds/ddsi/ddsi_cdrstream.h"
#include "fuzz_bytes.h"
#include "fuzz_check.h"
#include "pamhil.h"
#include "pamhil_topics.h"
#include "validate.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

static bool trace; /* PAMHIL_FUZZ_TRACE=1: one line per sample (replay) */

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc;
	(void)argv;
	trace = getenv("PAMHIL_FUZZ_TRACE") != NULL;
	return 0;
}

enum topic { T_VALVE, T_OPERATOR, T_DISTURBANCE, T_STEP, T_SERVER_CMD, T_COUNT };

static const char *const topic_names[T_COUNT] = {
	"ValveCommand", "OperatorInput", "Disturbance", "StepRequest", "ServerCommand",
};

static const dds_topic_descriptor_t *const topic_desc[T_COUNT] = {
	&pamhil_ValveCommand_desc, &pamhil_OperatorInput_desc, &pamhil_Disturbance_desc,
	&pamhil_StepRequest_desc, &pamhil_ServerCommand_desc,
};

union sample {
	pamhil_ValveCommand valve;
	pamhil_OperatorInput op;
	pamhil_Disturbance dist;
	pamhil_StepRequest step;
	pamhil_ServerCommand cmd;
};

/* ---- the seq tracker against what validate.h promises ---- */

#define MODEL_WRITERS 32

struct seq_model {
	struct seq_tracker t;
	bool known[MODEL_WRITERS];   /* accepted something since init or forget */
	uint64_t last[MODEL_WRITERS];
	unsigned live;               /* known writers */
	bool exact;                  /* no writer evicted yet: every verdict is known */
};

static void model_init(struct seq_model *m)
{
	memset(m, 0, sizeof *m);
	seq_tracker_init(&m->t);
	m->exact = true;
}

static uint64_t writer_handle(unsigned w)
{
	return 0x1000u + w;
}

/* got: the step's verdict on a sample whose fields and age passed; again:
 * the same step once more, for the repeat */
typedef bool (*step_fn)(const union sample *s, unsigned w, struct seq_tracker *t,
			struct validate_result *r);

static void model_accept(struct seq_model *m, unsigned w, uint64_t seq, bool got, bool resend,
			 const union sample *s, step_fn again)
{
	if (trace)
		fprintf(stderr, "fuzz_validate:   seq %llu of writer %u: %s\n", (unsigned long long)seq, w,
			got ? "applied" : "out of order");
	if (m->known[w]) {
		/* newer is always taken (tracked: newer; evicted: a new baseline) */
		if (seq > m->last[w])
			FUZZ_CHECK(got && !resend, "writer %u: seq %llu after %llu refused", w,
				   (unsigned long long)seq, (unsigned long long)m->last[w]);
		else if (seq == m->last[w] && m->exact)
			FUZZ_CHECK(got && resend, "writer %u: seq %llu again not taken as a resend", w,
				   (unsigned long long)seq);
		else if (m->exact)
			FUZZ_CHECK(!got, "writer %u: seq %llu after %llu accepted (%u live writers)",
				   w, (unsigned long long)seq, (unsigned long long)m->last[w], m->live);
	} else {
		FUZZ_CHECK(got, "writer %u seen first: seq %llu refused", w, (unsigned long long)seq);
		if (m->live == SEQ_TRACK_WRITERS)
			m->exact = false; /* one of the others lost its slot */
		else
			m->live++;
	}
	if (got) {
		m->known[w] = true;
		m->last[w] = seq;
		/* the same sample again at once: always a resend, never applied twice */
		struct validate_result r;
		FUZZ_CHECK(again(s, w, &m->t, &r) && r.resend, "writer %u: seq %llu taken twice", w,
			   (unsigned long long)seq);
	}
}

static void model_forget(struct seq_model *m, unsigned w)
{
	seq_tracker_forget(&m->t, writer_handle(w));
	if (m->known[w] && m->exact)
		m->live--;
	m->known[w] = false;
}

/* ---- building samples from bytes ---- */

static void read_sample(struct fuzz_bytes *in, enum topic t, const struct validate_limits *l,
			union sample *s)
{
	memset(s, 0, sizeof *s);
	switch (t) {
	case T_VALVE:
		s->valve.rig_id = fb_u32(in);
		s->valve.seq = fb_u64(in);
		s->valve.source_time_ns = (int64_t)fb_u64(in);
		s->valve.mode = (int32_t)fb_u32(in);
		s->valve.u = fb_double(in, 1.0);
		break;
	case T_OPERATOR:
		s->op.rig_id = fb_u32(in);
		s->op.seq = fb_u64(in);
		s->op.source_time_ns = (int64_t)fb_u64(in);
		s->op.force_N = fb_double(in, l->operator_force_max_N);
		break;
	case T_DISTURBANCE:
		s->dist.rig_id = fb_u32(in);
		s->dist.seq = fb_u64(in);
		s->dist.source_time_ns = (int64_t)fb_u64(in);
		s->dist.kind = (int32_t)fb_u32(in);
		s->dist.at_time_s = fb_double(in, l->fault_time_max_s);
		/* the bound the kind compares value with */
		s->dist.value = fb_double(in, s->dist.kind == pamhil_FAULT_LOAD_CHANGE ? l->load_max_kg
					  : s->dist.kind == pamhil_FAULT_LEAK ? l->leak_area_max_m2
									   : l->sensor_bias_max_m);
		s->dist.channel = (int32_t)fb_u32(in);
		break;
	case T_STEP:
		s->step.rig_id = fb_u32(in);
		s->step.seq = fb_u64(in);
		s->step.periods = fb_u32(in);
		s->step.valve_seq = fb_u64(in);
		s->step.operator_seq = fb_u64(in);
		break;
	case T_SERVER_CMD: {
		s->cmd.rig_id = fb_u32(in);
		s->cmd.seq = fb_u64(in);
		s->cmd.kind = (int32_t)fb_u32(in);
		/* string<256>: whatever came, cut to the bound and terminated (what
		 * the deserializer guarantees; the fuzzer may put NULs inside) */
		size_t n = fb_u16(in);
		char tmp[1024];
		n = fb_take(in, tmp, n < sizeof tmp ? n : sizeof tmp);
		if (n > sizeof s->cmd.arg - 1)
			n = sizeof s->cmd.arg - 1;
		memcpy(s->cmd.arg, tmp, n);
		s->cmd.arg[n] = '\0';
		break;
	}
	case T_COUNT:
		break;
	}
}

/* ---- what validate.h promises about a verdict ---- */

static void check_rejection(enum topic t, const struct validate_result *r)
{
	FUZZ_CHECK(r->cause >= 0 && r->cause < pamhil_REJECT_COUNT, "%s: cause %d", topic_names[t],
		   r->cause);
	FUZZ_CHECK(strcmp(pamhil_reject_name(r->cause), "unknown") != 0, "cause %d has no name",
		   r->cause);
	FUZZ_CHECK(fuzz_msg_is_one_line(r->msg, sizeof r->msg), "%s: message not one line: '%.*s'",
		   topic_names[t], (int)sizeof r->msg, r->msg);
	/* "ValveCommand.u = 1.5: must be in [-1, 1]": the topic and its field */
	size_t n = strlen(topic_names[t]);
	FUZZ_CHECK(strncmp(r->msg, topic_names[t], n) == 0 && (r->msg[n] == '.' || r->msg[n] == ':'),
		   "%s: message does not name the field: '%s'", topic_names[t], r->msg);
}

static bool validate(enum topic t, const union sample *s, const struct validate_limits *l,
		     struct validate_result *r)
{
	memset(r, 0x5a, sizeof *r);
	bool ok = false;
	switch (t) {
	case T_VALVE: ok = validate_valve_command(&s->valve, l, r); break;
	case T_OPERATOR: ok = validate_operator_input(&s->op, l, r); break;
	case T_DISTURBANCE: ok = validate_disturbance(&s->dist, l, r); break;
	case T_STEP: ok = validate_step_request(&s->step, l, r); break;
	case T_SERVER_CMD: ok = validate_server_command(&s->cmd, l, r); break;
	case T_COUNT: break;
	}
	if (!ok) {
		check_rejection(t, r);
		return false;
	}
	FUZZ_CHECK(r->cause == -1 && r->msg[0] == '\0', "%s accepted with cause %d",
		   topic_names[t], r->cause);
	switch (t) {
	case T_VALVE: {
		const pamhil_ValveCommand *v = &s->valve;
		FUZZ_CHECK(v->rig_id == l->rig_id, "ValveCommand of rig %u accepted", v->rig_id);
		FUZZ_CHECK(v->mode >= pamhil_VALVE_EXHAUST && v->mode <= pamhil_VALVE_PROPORTIONAL,
			   "ValveCommand.mode %d accepted", (int)v->mode);
		FUZZ_CHECK(isfinite(v->u) && v->u >= -1.0 && v->u <= 1.0, "ValveCommand.u %a accepted",
			   v->u);
		break;
	}
	case T_OPERATOR:
		FUZZ_CHECK(s->op.rig_id == l->rig_id, "OperatorInput of rig %u accepted", s->op.rig_id);
		FUZZ_CHECK(isfinite(s->op.force_N) && fabs(s->op.force_N) <= l->operator_force_max_N,
			   "OperatorInput.force_N %a accepted (bound %g)", s->op.force_N,
			   l->operator_force_max_N);
		break;
	case T_DISTURBANCE: {
		const pamhil_Disturbance *d = &s->dist;
		FUZZ_CHECK(d->rig_id == l->rig_id, "Disturbance of rig %u accepted", d->rig_id);
		FUZZ_CHECK(isfinite(d->at_time_s) && isfinite(d->value),
			   "Disturbance with at_time_s %a, value %a accepted", d->at_time_s, d->value);
		FUZZ_CHECK(d->at_time_s <= l->fault_time_max_s, "Disturbance.at_time_s %g accepted",
			   d->at_time_s);
		FUZZ_CHECK(d->kind >= 0 && d->kind < pamhil_FAULT_KIND_COUNT,
			   "Disturbance.kind %d accepted", (int)d->kind);
		if (d->kind == pamhil_FAULT_LOAD_CHANGE)
			FUZZ_CHECK(d->value >= 0 && d->value <= l->load_max_kg, "load %g kg accepted",
				   d->value);
		if (d->kind == pamhil_FAULT_LEAK)
			FUZZ_CHECK(d->value >= 0 && d->value <= l->leak_area_max_m2,
				   "leak %g m^2 accepted", d->value);
		if (d->kind == pamhil_FAULT_SENSOR_BIAS || d->kind == pamhil_FAULT_SENSOR_STUCK ||
		    d->kind == pamhil_FAULT_SENSOR_NOISE)
			FUZZ_CHECK(d->channel == pamhil_SENSOR_PRESSURE ||
					   d->channel == pamhil_SENSOR_POSITION,
				   "sensor fault on channel %d accepted", (int)d->channel);
		if (d->kind == pamhil_FAULT_SENSOR_BIAS)
			FUZZ_CHECK(fabs(d->value) <= (d->channel == pamhil_SENSOR_PRESSURE
							     ? l->sensor_bias_max_Pa
							     : l->sensor_bias_max_m),
				   "bias %g on channel %d accepted", d->value, (int)d->channel);
		if (d->kind == pamhil_FAULT_SENSOR_NOISE)
			FUZZ_CHECK(d->value >= 0 && d->value <= (d->channel == pamhil_SENSOR_PRESSURE
								     ? l->sensor_noise_max_Pa
								     : l->sensor_noise_max_m),
				   "noise sigma %g on channel %d accepted", d->value, (int)d->channel);
		break;
	}
	case T_STEP:
		FUZZ_CHECK(s->step.rig_id == l->rig_id, "StepRequest of rig %u accepted", s->step.rig_id);
		FUZZ_CHECK(l->lockstep, "StepRequest accepted outside lockstep");
		FUZZ_CHECK(s->step.periods <= l->step_periods_max, /* 0: a probe */
			   "StepRequest.periods %u accepted", s->step.periods);
		break;
	case T_SERVER_CMD:
		FUZZ_CHECK(s->cmd.rig_id == l->rig_id, "ServerCommand of rig %u accepted", s->cmd.rig_id);
		FUZZ_CHECK(s->cmd.kind >= pamhil_SERVER_SAFETY_RESET &&
				   s->cmd.kind <= pamhil_SERVER_PLANT_RESET,
			   "ServerCommand.kind %d accepted", (int)s->cmd.kind);
		if (s->cmd.kind == pamhil_SERVER_RECORD_START) {
			const char *a = s->cmd.arg;
			size_t n = strlen(a);
			FUZZ_CHECK(l->record_dir_set, "RECORD_START accepted without a record_dir");
			FUZZ_CHECK(n >= 5 && n <= 128, "RECORD_START name of %zu bytes accepted", n);
			FUZZ_CHECK(a[0] != '.' && strchr(a, '/') == NULL && strstr(a, "..") == NULL,
				   "RECORD_START name '%s' accepted", a);
			FUZZ_CHECK(strspn(a, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._+-") == n,
				   "RECORD_START name with a byte outside the set accepted");
			FUZZ_CHECK(strcasecmp(a + n - 4, ".csv") == 0 || strcasecmp(a + n - 5, ".mcap") == 0,
				   "RECORD_START name '%s' without .csv or .mcap accepted", a);
		}
		break;
	case T_COUNT:
		break;
	}
	return true;
}

/* ---- Cyclone's deserializer ---- */

/* Encapsulation identifier (big-endian on the wire) -> byte swap, XCDR
 * version; false for what Cyclone 0.10.2 refuses for a final type. */
static bool encapsulation(uint16_t id, bool *bswap, uint32_t *xcdr)
{
	switch (id) {
	case 0x0000: *bswap = true; *xcdr = 1; return true;  /* CDR_BE */
	case 0x0001: *bswap = false; *xcdr = 1; return true; /* CDR_LE */
	case 0x0006: *bswap = true; *xcdr = 2; return true;  /* CDR2_BE */
	case 0x0007: *bswap = false; *xcdr = 2; return true; /* CDR2_LE */
	default: return false;
	}
}

/* Serialized bytes -> sample, as a reader gets it. */
static bool from_cdr(enum topic t, const uint8_t *cdr, size_t len, union sample *s)
{
	if (len < 4)
		return false;
	bool bswap;
	uint32_t xcdr;
	if (!encapsulation((uint16_t)(cdr[0] << 8 | cdr[1]), &bswap, &xcdr))
		return false;
	uint32_t pad = cdr[3] & 3u; /* options: padding bytes at the end */
	uint32_t size = (uint32_t)(len - 4);
	if (size < pad)
		return false;
	size -= pad;
	/* an 8-aligned copy, like a serdata's payload */
	uint64_t buf[(1024 + 7) / 8];
	if (size > sizeof buf)
		return false;
	memcpy(buf, cdr + 4, size);
	uint32_t off = 0;
	if (dds_stream_normalize_data((char *)buf, &off, size, bswap, xcdr,
				      topic_desc[t]->m_ops) == NULL) {
		if (trace)
			fprintf(stderr, "fuzz_validate: %s: %u CDR bytes refused by Cyclone\n",
				topic_names[t], size);
		return false;
	}
	dds_istream_t is;
	dds_istream_init(&is, size, buf, xcdr);
	memset(s, 0, sizeof *s);
	dds_stream_read(&is, (char *)s, topic_desc[t]->m_ops);
	dds_istream_fini(&is);
	if (t == T_SERVER_CMD)
		FUZZ_CHECK(memchr(s->cmd.arg, '\0', sizeof s->cmd.arg) != NULL,
			   "deserialized ServerCommand.arg not terminated within string<256>");
	return true;
}

/* Sample -> CDR (little endian, XCDR1) with the encapsulation header. */
static size_t to_cdr(enum topic t, const union sample *s, uint8_t *out, size_t cap)
{
	dds_ostream_t os;
	dds_ostream_init(&os, 0, 1);
	dds_stream_write(&os, (const char *)s, topic_desc[t]->m_ops);
	size_t n = os.m_index;
	FUZZ_CHECK(n + 4 <= cap, "%s serialized to %zu bytes", topic_names[t], n);
	out[0] = 0x00;
	out[1] = 0x01; /* CDR_LE */
	out[2] = out[3] = 0;
	memcpy(out + 4, os.m_buffer, n);
	dds_ostream_fini(&os);
	return n + 4;
}

static bool same_sample(enum topic t, const union sample *a, const union sample *b)
{
	switch (t) {
	case T_VALVE:
		return a->valve.rig_id == b->valve.rig_id && a->valve.seq == b->valve.seq &&
		       a->valve.source_time_ns == b->valve.source_time_ns &&
		       a->valve.mode == b->valve.mode && !memcmp(&a->valve.u, &b->valve.u, 8);
	case T_OPERATOR:
		return a->op.rig_id == b->op.rig_id && a->op.seq == b->op.seq &&
		       a->op.source_time_ns == b->op.source_time_ns &&
		       !memcmp(&a->op.force_N, &b->op.force_N, 8);
	case T_DISTURBANCE:
		return a->dist.rig_id == b->dist.rig_id && a->dist.seq == b->dist.seq &&
		       a->dist.source_time_ns == b->dist.source_time_ns &&
		       a->dist.kind == b->dist.kind && a->dist.channel == b->dist.channel &&
		       !memcmp(&a->dist.at_time_s, &b->dist.at_time_s, 8) &&
		       !memcmp(&a->dist.value, &b->dist.value, 8);
	case T_STEP:
		return !memcmp(&a->step, &b->step, sizeof a->step) ||
		       (a->step.rig_id == b->step.rig_id && a->step.seq == b->step.seq &&
			a->step.periods == b->step.periods && a->step.valve_seq == b->step.valve_seq &&
			a->step.operator_seq == b->step.operator_seq);
	case T_SERVER_CMD:
		return a->cmd.rig_id == b->cmd.rig_id && a->cmd.seq == b->cmd.seq &&
		       a->cmd.kind == b->cmd.kind && strcmp(a->cmd.arg, b->cmd.arg) == 0;
	case T_COUNT:
		break;
	}
	return false;
}

/* ---- a command's whole step, as comms.c runs it ---- */

#define FUZZ_NOW_NS (INT64_C(1) << 40)
#define FUZZ_MAX_AGE_S 0.5

static struct validate_limits step_limits; /* the run's limits, for the step_fn */

static bool valve_step(const union sample *s, unsigned w, struct seq_tracker *t,
		       struct validate_result *r)
{
	return validate_valve_sample(&s->valve, writer_handle(w), FUZZ_NOW_NS, &step_limits, t, r);
}

static bool operator_step(const union sample *s, unsigned w, struct seq_tracker *t,
			  struct validate_result *r)
{
	return validate_operator_sample(&s->op, writer_handle(w), FUZZ_NOW_NS, &step_limits, t, r);
}

/* The step's verdict against the fields' verdict and the model: a sample
 * whose fields fail is refused for the same cause and leaves the tracker;
 * a stale one is STALE and leaves it; the others are the seq's. */
static void take_command(enum topic t, const union sample *s, bool fields_ok,
			 const struct validate_result *fields, struct seq_model *m, unsigned w)
{
	step_fn step = t == T_VALVE ? valve_step : operator_step;
	int64_t src = t == T_VALVE ? s->valve.source_time_ns : s->op.source_time_ns;
	uint64_t seq = t == T_VALVE ? s->valve.seq : s->op.seq;
	struct seq_tracker before = m->t;
	struct validate_result r;
	bool ok = step(s, w, &m->t, &r);
	if (!fields_ok) {
		FUZZ_CHECK(!ok && r.cause == fields->cause && !strcmp(r.msg, fields->msg),
			   "%s: the step's verdict '%s' is not the fields' '%s'", topic_names[t], r.msg,
			   fields->msg);
		FUZZ_CHECK(!memcmp(&before, &m->t, sizeof before),
			   "%s refused by its fields moved the tracker", topic_names[t]);
		return;
	}
	if (!ok)
		check_rejection(t, &r);
	double age = (double)(int64_t)((uint64_t)FUZZ_NOW_NS - (uint64_t)src) * 1e-9;
	if (step_limits.command_max_age_s > 0.0 && age > step_limits.command_max_age_s) {
		FUZZ_CHECK(!ok && r.cause == pamhil_REJECT_STALE, "%s %.3f s old: not refused as stale",
			   topic_names[t], age);
		FUZZ_CHECK(!memcmp(&before, &m->t, sizeof before), "a stale %s moved the tracker",
			   topic_names[t]);
		return;
	}
	FUZZ_CHECK(ok || r.cause == pamhil_REJECT_OUT_OF_ORDER, "%s: refused by the step as %s",
		   topic_names[t], pamhil_reject_name(r.cause));
	model_accept(m, w, seq, ok, ok && r.resend, s, step);
}

static void take(enum topic t, const union sample *s, const struct validate_limits *l,
		 struct seq_model *valve, struct seq_model *op, unsigned w)
{
	struct validate_result r;
	bool ok = validate(t, s, l, &r);
	if (trace)
		fprintf(stderr, "fuzz_validate: %s writer %u: %s\n", topic_names[t], w,
			ok ? "accepted" : r.msg);
	if (t == T_VALVE)
		take_command(t, s, ok, &r, valve, w);
	else if (t == T_OPERATOR)
		take_command(t, s, ok, &r, op, w);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct fuzz_bytes in = {data, size};
	struct validate_limits l;
	validate_limits_default(&l);
	/* the configurable limits, within their [server] bounds */
	l.rig_id = fb_u16(&in);
	uint8_t f = fb_u8(&in);
	l.operator_force_max_N = f == 1 ? 200.0 : f * 10000.0 / 255.0; /* 1: the default */
	uint8_t flags = fb_u8(&in);
	l.lockstep = flags & 1;
	l.command_max_age_s = flags & 2 ? FUZZ_MAX_AGE_S : 0.0;
	l.record_dir_set = flags & 4;
	step_limits = l;

	static struct seq_model valve, op;
	model_init(&valve);
	model_init(&op);
	union sample s, s2;
	static uint8_t cdr[2048];

	while (fb_left(&in)) {
		uint8_t tag = fb_u8(&in);
		unsigned kind = tag & 7, w = tag >> 3;
		switch (kind) {
		case 0: case 1: case 2: case 3: case 4:
			read_sample(&in, (enum topic)kind, &l, &s);
			take((enum topic)kind, &s, &l, &valve, &op, w);
			break;
		case 5:
			model_forget(fb_u8(&in) & 0x80 ? &op : &valve, w);
			break;
		case 6: {
			enum topic t = (enum topic)(fb_u8(&in) % T_COUNT);
			size_t n = fb_u16(&in) % 1024;
			n = fb_take(&in, cdr, n);
			if (from_cdr(t, cdr, n, &s))
				take(t, &s, &l, &valve, &op, w);
			break;
		}
		case 7: {
			enum topic t = (enum topic)(fb_u8(&in) % T_COUNT);
			read_sample(&in, t, &l, &s);
			size_t n = to_cdr(t, &s, cdr, sizeof cdr);
			FUZZ_CHECK(from_cdr(t, cdr, n, &s2), "%s: Cyclone refused its own CDR",
				   topic_names[t]);
			FUZZ_CHECK(same_sample(t, &s, &s2), "%s changed on the wire", topic_names[t]);
			struct validate_result r1, r2;
			bool ok1 = validate(t, &s, &l, &r1), ok2 = validate(t, &s2, &l, &r2);
			FUZZ_CHECK(ok1 == ok2 && r1.cause == r2.cause && !strcmp(r1.msg, r2.msg),
				   "%s: verdicts differ before and after the wire: '%s' / '%s'",
				   topic_names[t], r1.msg, r2.msg);
			take(t, &s2, &l, &valve, &op, w);
			break;
		}
		}
	}
	return 0;
}
