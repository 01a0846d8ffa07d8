/* pamctl_json.c - JSON writer and the status / safety status printers
 * (pamctl_json.h). Doubles are written with %.10g: enough for every figure
 * pamctl prints, and short enough to read.
 */
#include <inttypes.h>
#include <math.h>
#include <string.h>

#include "pamctl_json.h"
#include "pamhil_text.h"
#include "pamhil_topics.h"

static void json_key(struct pamctl_json *j, const char *key)
{
	if (j->need_comma[j->depth])
		fputc(',', j->f);
	j->need_comma[j->depth] = true;
	if (key != NULL)
		fprintf(j->f, "\"%s\":", key); /* keys are our own identifiers: no escaping */
}

void pamctl_json_begin(struct pamctl_json *j, FILE *f)
{
	j->f = f;
	j->depth = 0;
	j->need_comma[0] = false;
	fputc('{', f);
}

void pamctl_json_end(struct pamctl_json *j)
{
	while (j->depth > 0)
		pamctl_json_close(j);
	fputs("}\n", j->f);
	fflush(j->f);
}

void pamctl_json_object(struct pamctl_json *j, const char *key)
{
	json_key(j, key);
	fputc('{', j->f);
	if (j->depth + 1 < PAMCTL_JSON_MAX_DEPTH)
		j->depth++;
	j->need_comma[j->depth] = false;
}

void pamctl_json_close(struct pamctl_json *j)
{
	fputc('}', j->f);
	if (j->depth > 0)
		j->depth--;
}

void pamctl_json_double(struct pamctl_json *j, const char *key, double v)
{
	json_key(j, key);
	if (isfinite(v))
		fprintf(j->f, "%.10g", v);
	else
		fputs("null", j->f);
}

void pamctl_json_u64(struct pamctl_json *j, const char *key, uint64_t v)
{
	json_key(j, key);
	fprintf(j->f, "%" PRIu64, v);
}

void pamctl_json_i64(struct pamctl_json *j, const char *key, int64_t v)
{
	json_key(j, key);
	fprintf(j->f, "%" PRId64, v);
}

void pamctl_json_bool(struct pamctl_json *j, const char *key, bool v)
{
	json_key(j, key);
	fputs(v ? "true" : "false", j->f);
}

void pamctl_json_null(struct pamctl_json *j, const char *key)
{
	json_key(j, key);
	fputs("null", j->f);
}

static void put_file(void *f, const char *p, size_t n)
{
	fwrite(p, 1, n, f);
}

void pamctl_json_string(struct pamctl_json *j, const char *key, const char *s)
{
	json_key(j, key);
	pamhil_json_write_string(s, strlen(s), put_file, j->f);
}

/* A nested type whose fields share a unit suffix ("_us" of TimingStats):
 * the suffix, which moves to the object's key ("wake_latency_us": {"min"}). */
static const char *shared_suffix(const struct pamhil_type *t)
{
	const char *u = strrchr(t->fields[0].name, '_');
	for (unsigned i = 0; u != NULL && i < t->n_fields; i++) {
		size_t n = strlen(t->fields[i].name), k = strlen(u);
		if (n <= k || strcmp(t->fields[i].name + n - k, u) != 0)
			return NULL;
	}
	return u;
}

static void field_json(struct pamctl_json *j, const char *key, const struct pamhil_field *f,
		       const unsigned char *base)
{
	const unsigned char *m = base + f->offset;
	uint64_t u64;
	uint32_t u32;
	int64_t i64;
	int32_t i32;
	double d;
	bool b;
	if (f->kind == PAMHIL_KIND_U64 && f->enum_use == PAMHIL_ENUM_INDEX) {
		/* counts by cause: an object by name, then their total */
		uint64_t total = 0;
		pamctl_json_object(j, key);
		for (unsigned i = 0; i < f->count; i++) {
			memcpy(&u64, m + 8 * i, 8);
			pamctl_json_u64(j, pamhil_enum_name(f->enumeration, (int32_t)i), u64);
			total += u64;
		}
		pamctl_json_close(j);
		char k[64];
		snprintf(k, sizeof k, "%s_total", key);
		pamctl_json_u64(j, k, total);
		return;
	}
	switch (f->kind) {
	case PAMHIL_KIND_U32: memcpy(&u32, m, 4); pamctl_json_u64(j, key, u32); break;
	case PAMHIL_KIND_U64: memcpy(&u64, m, 8); pamctl_json_u64(j, key, u64); break;
	case PAMHIL_KIND_I64: memcpy(&i64, m, 8); pamctl_json_i64(j, key, i64); break;
	case PAMHIL_KIND_I32:
		memcpy(&i32, m, 4);
		if (f->enum_use == PAMHIL_ENUM_VALUE)
			pamctl_json_string(j, key, pamhil_enum_name(f->enumeration, i32));
		else
			pamctl_json_i64(j, key, i32);
		break;
	case PAMHIL_KIND_F64: memcpy(&d, m, 8); pamctl_json_double(j, key, d); break;
	case PAMHIL_KIND_BOOL: memcpy(&b, m, sizeof b); pamctl_json_bool(j, key, b); break;
	case PAMHIL_KIND_STRING: pamctl_json_string(j, key, (const char *)m); break;
	case PAMHIL_KIND_STRUCT: {
		const char *suffix = shared_suffix(f->type);
		char k[64], inner[64];
		snprintf(k, sizeof k, "%s%s", key, suffix != NULL ? suffix : "");
		pamctl_json_object(j, k);
		for (unsigned i = 0; i < f->type->n_fields; i++) {
			const struct pamhil_field *g = &f->type->fields[i];
			snprintf(inner, sizeof inner, "%.*s", (int)(strlen(g->name) - (suffix ? strlen(suffix) : 0)),
				 g->name);
			field_json(j, inner, g, m);
		}
		pamctl_json_close(j);
		break;
	}
	}
}

/* the fields scripts have read first, in this order; the rest follow in
 * IDL order, so a field added to ServerStatus is printed without a change
 * here */
static const char *const status_lead[] = {"rig_id", "seq", "mode"};

static bool is_lead(const char *name)
{
	for (size_t i = 0; i < sizeof status_lead / sizeof status_lead[0]; i++)
		if (strcmp(name, status_lead[i]) == 0)
			return true;
	return false;
}

void pamctl_status_json(FILE *f, const pamhil_ServerStatus *st)
{
	const struct pamhil_type *t = &pamhil_type_ServerStatus;
	struct pamctl_json j;
	pamctl_json_begin(&j, f);
	for (size_t i = 0; i < sizeof status_lead / sizeof status_lead[0]; i++)
		field_json(&j, status_lead[i], pamhil_type_field(t, status_lead[i]), (const void *)st);
	for (unsigned i = 0; i < t->n_fields; i++)
		if (!is_lead(t->fields[i].name))
			field_json(&j, t->fields[i].name, &t->fields[i], (const void *)st);
	pamctl_json_end(&j);
}

static void timing_text(FILE *f, const char *what, const pamhil_TimingStats *t)
{
	fprintf(f, "%-13s min %.1f  mean %.1f  p50 %.1f  p99 %.1f  max %.1f us\n", what,
		t->min_us, t->mean_us, t->p50_us, t->p99_us, t->max_us);
}

void pamctl_status_text(FILE *f, const pamhil_ServerStatus *st)
{
	fprintf(f, "rig %" PRIu32 ": mode %s, %.0f Hz, up %.1f s, plant time %.3f s, %" PRIu64
		   " periods\n",
		st->rig_id, pamhil_mode_name(st->mode), st->rate_hz, st->uptime_s, st->t_sim_s,
		st->periods);
	fprintf(f, "scheduling    %s; overruns %" PRIu64 ", missed periods %" PRIu64
		   ", states dropped %" PRIu64 "%s\n",
		st->rt_scheduling ? "SCHED_FIFO" : "normal (no real-time priority)", st->overruns,
		st->missed_periods, st->states_dropped, st->recording ? "; recording" : "");
	fprintf(f, "security      %s\n", st->secured ? "DDS Security on"
		: st->insecure ? "NONE: rig mode running open ([dds] insecure = true)" : "none");
	if (st->reference_replayed)
		fprintf(f, "reference     replayed from the server's stimulus (a Reference with every state)\n");
	if (st->residual_samples > 0)
		fprintf(f, "twin residual p99 |x| %.3f mm, |p| %.2f kPa over %" PRIu64 " measured periods\n",
			st->residual_x_p99_m * 1e3, st->residual_pressure_p99_MPa * 1e3, st->residual_samples);
	timing_text(f, "wake latency", &st->wake_latency);
	timing_text(f, "compute", &st->compute);
	fprintf(f, "commands      %" PRIu64 " applied, %" PRIu64 " superseded; rejected:", st->commands_applied,
		st->commands_superseded);
	uint64_t total = 0;
	for (int32_t i = 0; i < pamhil_REJECT_COUNT; i++) {
		total += st->rejected[i];
		if (st->rejected[i] != 0)
			fprintf(f, " %s %" PRIu64, pamhil_reject_name(i), st->rejected[i]);
	}
	fprintf(f, "%s\n", total == 0 ? " none" : "");
	fprintf(f, "safety        %s", pamhil_safety_state_name(st->safety_state));
	if (st->safety_state != pamhil_SAFETY_NORMAL)
		fprintf(f, " (%s)", pamhil_cause_name(st->safety_cause));
	fprintf(f, ", %" PRIu64 " trips\n", st->safety_trips);
	if (st->command_seq != 0 && st->command_status >= 0)
		fprintf(f, "last command  %" PRIu64 ": done\n", st->command_seq);
	else if (st->command_seq != 0)
		fprintf(f, "last command  %" PRIu64 ": refused (%s): %s\n", st->command_seq,
			pamhil_reject_name(-st->command_status - 1), st->command_reason);
}

void pamctl_safety_json(FILE *f, const pamhil_ServerStatus *st, const pamhil_SafetyEvent *ev)
{
	struct pamctl_json j;
	pamctl_json_begin(&j, f);
	pamctl_json_string(&j, "state", pamhil_safety_state_name(st->safety_state));
	pamctl_json_string(&j, "cause", pamhil_cause_name(st->safety_cause));
	pamctl_json_u64(&j, "trips", st->safety_trips);
	if (ev == NULL) {
		pamctl_json_null(&j, "last_event");
	} else {
		pamctl_json_object(&j, "last_event");
		pamctl_json_u64(&j, "period", ev->period);
		pamctl_json_double(&j, "t_sim_s", ev->t_sim_s);
		pamctl_json_string(&j, "from", pamhil_safety_state_name(ev->from_state));
		pamctl_json_string(&j, "to", pamhil_safety_state_name(ev->to_state));
		pamctl_json_string(&j, "cause", pamhil_cause_name(ev->cause));
		pamctl_json_bool(&j, "damper", (ev->actions & pamhil_ACTION_DAMPER) != 0);
		pamctl_json_bool(&j, "valve_hold", (ev->actions & pamhil_ACTION_VALVE_HOLD) != 0);
		pamctl_json_bool(&j, "valve_safe", (ev->actions & pamhil_ACTION_VALVE_SAFE) != 0);
		pamctl_json_bool(&j, "block_commands",
				 (ev->actions & pamhil_ACTION_BLOCK_COMMANDS) != 0);
		pamctl_json_double(&j, "arm_position_m", ev->arm_position_m);
		pamctl_json_double(&j, "arm_velocity_m_s", ev->arm_velocity_m_s);
		pamctl_json_double(&j, "arm_accel_m_s2", ev->arm_accel_m_s2);
		pamctl_json_double(&j, "pressure_MPa_gauge", ev->pressure_MPa_gauge);
		pamctl_json_double(&j, "load_estimate_kg", ev->load_estimate_kg);
		pamctl_json_double(&j, "value", ev->detail);
		pamctl_json_double(&j, "bound", ev->bound);
		pamctl_json_u64(&j, "faults", ev->faults);
		if (ev->fault_time_s >= 0.0)
			pamctl_json_double(&j, "fault_time_s", ev->fault_time_s);
		else
			pamctl_json_null(&j, "fault_time_s");
		pamctl_json_close(&j);
	}
	pamctl_json_end(&j);
}

void pamctl_safety_text(FILE *f, const pamhil_ServerStatus *st, const pamhil_SafetyEvent *ev)
{
	fprintf(f, "safety %s", pamhil_safety_state_name(st->safety_state));
	if (st->safety_state != pamhil_SAFETY_NORMAL)
		fprintf(f, " (cause %s)", pamhil_cause_name(st->safety_cause));
	fprintf(f, ", %" PRIu64 " trips\n", st->safety_trips);
	if (ev != NULL)
		fprintf(f, "last event: period %" PRIu64 ", t %.4f s, %s -> %s, cause %s, "
			   "value %.4g (bound %.4g), X_M %.4f m, X_M' %.4f m/s%s\n",
			ev->period, ev->t_sim_s, pamhil_safety_state_name(ev->from_state),
			pamhil_safety_state_name(ev->to_state), pamhil_cause_name(ev->cause),
			ev->detail, ev->bound, ev->arm_position_m, ev->arm_velocity_m_s,
			(ev->actions & pamhil_ACTION_DAMPER) ? ", damper engaged" : "");
}
