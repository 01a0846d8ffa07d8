/* test_ctl_units.c - pamctl's pieces without a server: bounded number and
 * duration parsing, flag scanning, the names of every enumeration (checked
 * against libpamsafety's and pamhild's own tables), the JSON of
 * `pamctl status --json` and `pamctl safety status --json`, and when
 * `safety status` holds the server's last SafetyEvent.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "pam_safety.h"
#include "pamctl_args.h"
#include "pamctl_json.h"
#include "pamctl_names.h"
#include "pamctl_session.h"
#include "pamhil_topics.h"
#include "validate.h"

static void test_parse_double_bounds(void **state)
{
	(void)state;
	struct pamctl_err err;
	double v = 42.0;
	assert_int_equal(pamctl_parse_double("0.5", "U", -1, 1, &v, &err), 0);
	assert_true(v == 0.5);
	assert_int_equal(pamctl_parse_double("-1", "U", -1, 1, &v, &err), 0);
	assert_true(v == -1.0);
	v = 42.0;
	assert_int_equal(pamctl_parse_double("1.5", "valve prop U", -1, 1, &v, &err), -1);
	assert_true(v == 42.0); /* untouched on error */
	assert_non_null(strstr(err.msg, "valve prop U"));
	assert_non_null(strstr(err.msg, "[-1, 1]"));
	assert_int_equal(pamctl_parse_double("nan", "U", -1, 1, &v, &err), -1);
	assert_int_equal(pamctl_parse_double("inf", "U", -1, 1, &v, &err), -1);
	assert_int_equal(pamctl_parse_double("0.5x", "U", -1, 1, &v, &err), -1);
	assert_int_equal(pamctl_parse_double("", "U", -1, 1, &v, &err), -1);
	assert_int_equal(pamctl_parse_double(NULL, "U", -1, 1, &v, &err), -1);
	assert_non_null(strstr(err.msg, "missing"));
	assert_null(strchr(err.msg, '\n')); /* one line */
}

static void test_parse_u64(void **state)
{
	(void)state;
	struct pamctl_err err;
	uint64_t n = 7;
	assert_int_equal(pamctl_parse_u64("232", "--domain", 0, 232, &n, &err), 0);
	assert_int_equal(n, 232);
	assert_int_equal(pamctl_parse_u64("233", "--domain", 0, 232, &n, &err), -1);
	assert_non_null(strstr(err.msg, "--domain"));
	assert_non_null(strstr(err.msg, "232"));
	assert_int_equal(pamctl_parse_u64("-1", "--rig-id", 0, 65535, &n, &err), -1);
	assert_int_equal(pamctl_parse_u64("1.5", "step N", 1, 100, &n, &err), -1);
	assert_int_equal(pamctl_parse_u64("99999999999999999999999", "step N", 1, 100, &n, &err), -1);
	assert_int_equal(n, 232);
}

static void test_parse_duration(void **state)
{
	(void)state;
	struct pamctl_err err;
	double s = 0;
	assert_int_equal(pamctl_parse_duration("10s", "--for", 1e-3, 100, &s, &err), 0);
	assert_true(s == 10.0);
	assert_int_equal(pamctl_parse_duration("500ms", "--for", 1e-3, 100, &s, &err), 0);
	assert_true(fabs(s - 0.5) < 1e-12);
	assert_int_equal(pamctl_parse_duration("2", "--for", 1e-3, 100, &s, &err), 0);
	assert_true(s == 2.0);
	assert_int_equal(pamctl_parse_duration("1min", "--for", 1e-3, 100, &s, &err), 0);
	assert_true(s == 60.0);
	assert_int_equal(pamctl_parse_duration("250us", "--for", 1e-6, 100, &s, &err), 0);
	assert_true(fabs(s - 250e-6) < 1e-15);
	assert_int_equal(pamctl_parse_duration("2min", "--for", 1e-3, 100, &s, &err), -1);
	assert_non_null(strstr(err.msg, "out of range"));
	assert_int_equal(pamctl_parse_duration("10h", "--for", 1e-3, 100, &s, &err), -1);
	assert_non_null(strstr(err.msg, "not a duration"));
	assert_int_equal(pamctl_parse_duration("-1s", "--for", 1e-3, 100, &s, &err), -1);
	assert_int_equal(pamctl_parse_duration("s", "--for", 1e-3, 100, &s, &err), -1);
}

static void test_scan_args(void **state)
{
	(void)state;
	struct pamctl_err err;
	struct pamctl_flag flags[] = {{.name = "--json"}, {.name = "--for", .takes_value = true}};
	const char *pos[2];
	size_t npos;
	char *ok[] = {"prop", "--for", "2s", "-0.5", "--json"};
	assert_int_equal(pamctl_scan_args("valve", 5, ok, flags, 2, pos, 2, &npos, &err), 0);
	assert_int_equal(npos, 2);
	assert_string_equal(pos[0], "prop");
	assert_string_equal(pos[1], "-0.5"); /* a negative number stays positional */
	assert_true(flags[0].present);
	assert_string_equal(flags[1].value, "2s");
	char *unknown[] = {"--jsn"};
	assert_int_equal(pamctl_scan_args("status", 1, unknown, flags, 2, pos, 2, &npos, &err), -1);
	assert_non_null(strstr(err.msg, "--jsn"));
	char *novalue[] = {"x", "--for"};
	assert_int_equal(pamctl_scan_args("record", 2, novalue, flags, 2, pos, 2, &npos, &err), -1);
	assert_non_null(strstr(err.msg, "needs a value"));
	char *extra[] = {"a", "b", "c"};
	assert_int_equal(pamctl_scan_args("valve", 3, extra, flags, 2, pos, 2, &npos, &err), -1);
	assert_non_null(strstr(err.msg, "'c'"));
	char *twice[] = {"--json", "--json"};
	assert_int_equal(pamctl_scan_args("status", 2, twice, flags, 2, pos, 2, &npos, &err), -1);
}

/* the names scripts see must be those of the libraries that define them */
static void test_names_match_libraries(void **state)
{
	(void)state;
	for (int c = 0; c < PAM_CAUSE_COUNT; c++)
		assert_string_equal(pamhil_cause_name(c), pam_trip_cause_name((enum pam_trip_cause)c));
	assert_string_equal(pamhil_cause_name(pamhil_CAUSE_WATCHDOG), "watchdog");
	assert_string_equal(pamhil_cause_name(pamhil_CAUSE_LOAD_SEPARATION), "load_separation");
	assert_string_equal(pamhil_cause_name(pamhil_CAUSE_OVERSPEED), "overspeed");
	assert_string_equal(pamhil_cause_name(-1), "unknown");
	assert_string_equal(pamhil_cause_name(pamhil_CAUSE_COUNT), "unknown");
	assert_string_equal(pamhil_safety_state_name(pamhil_SAFETY_NORMAL), "normal");
	assert_string_equal(pamhil_safety_state_name(pamhil_SAFETY_TRIPPED), "tripped");
	assert_string_equal(pamhil_safety_state_name(7), "unknown");
	for (int r = 0; r < pamhil_REJECT_COUNT; r++)
		assert_string_not_equal(pamhil_reject_name(r), "unknown");
	assert_string_equal(pamhil_reject_name(pamhil_REJECT_COUNT), "unknown");
	assert_string_equal(pamhil_mode_name(pamhil_MODE_LOCKSTEP), "lockstep");
	assert_string_equal(pamhil_mode_name(99), "unknown");
	assert_int_equal(pamctl_valve_from_name("fill"), pamhil_VALVE_FILL);
	assert_int_equal(pamctl_valve_from_name("hold"), pamhil_VALVE_HOLD);
	assert_int_equal(pamctl_valve_from_name("exhaust"), pamhil_VALVE_EXHAUST);
	assert_int_equal(pamctl_valve_from_name("prop"), pamhil_VALVE_PROPORTIONAL);
	assert_int_equal(pamctl_valve_from_name("open"), -1);
	assert_int_equal(pamctl_sensor_from_name("position"), pamhil_SENSOR_POSITION);
	assert_int_equal(pamctl_sensor_from_name("force"), -1);
	for (int k = 0; k < pamhil_FAULT_KIND_COUNT; k++)
		assert_string_not_equal(pamhil_fault_name(k), "unknown");
}

static char *capture(void (*fn)(FILE *, const void *, const void *), const void *a, const void *b)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	assert_non_null(f);
	fn(f, a, b);
	fclose(f);
	return buf;
}

static void status_json(FILE *f, const void *a, const void *b)
{
	(void)b;
	pamctl_status_json(f, a);
}

static void safety_json(FILE *f, const void *a, const void *b)
{
	pamctl_safety_json(f, a, b);
}

static void test_status_json(void **state)
{
	(void)state;
	pamhil_ServerStatus st;
	memset(&st, 0, sizeof st);
	st.rig_id = 3;
	st.mode = pamhil_MODE_LOCKSTEP;
	st.rate_hz = 1000;
	st.wake_latency = (pamhil_TimingStats){.min_us = 1, .mean_us = 2.5, .p50_us = 3,
					       .p99_us = 4, .max_us = NAN};
	st.compute = (pamhil_TimingStats){.min_us = 0.5, .mean_us = 1, .p50_us = 1, .p99_us = 2,
					  .max_us = 9};
	st.rejected[pamhil_REJECT_U_RANGE] = 4;
	st.rejected[pamhil_REJECT_BLOCKED] = 2;
	st.safety_state = pamhil_SAFETY_TRIPPED;
	st.safety_cause = pamhil_CAUSE_WATCHDOG;
	st.safety_trips = 1;
	st.rt_scheduling = true;
	char *out = capture(status_json, &st, NULL);
	assert_non_null(strstr(out, "\"mode\":\"lockstep\""));
	assert_non_null(strstr(out, "\"wake_latency_us\":{\"min\":1,\"mean\":2.5,\"p50\":3,"
				    "\"p99\":4,\"max\":null}")); /* NaN -> null */
	assert_non_null(strstr(out, "\"compute_us\":{\"min\":0.5,\"mean\":1,\"p50\":1,\"p99\":2,"
				    "\"max\":9}"));
	assert_non_null(strstr(out, "\"u_range\":4"));
	assert_non_null(strstr(out, "\"blocked\":2"));
	assert_non_null(strstr(out, "\"rejected_total\":6"));
	assert_non_null(strstr(out, "\"safety_state\":\"tripped\""));
	assert_non_null(strstr(out, "\"safety_cause\":\"watchdog\""));
	assert_non_null(strstr(out, "\"rt_scheduling\":true"));
	/* every field of the IDL's ServerStatus, a field added included, is a key */
	for (unsigned i = 0; i < pamhil_type_ServerStatus.n_fields; i++) {
		char key[80];
		snprintf(key, sizeof key, "\"%s", pamhil_type_ServerStatus.fields[i].name);
		assert_non_null(strstr(out, key));
	}
	/* one object on one line */
	assert_int_equal(out[0], '{');
	assert_ptr_equal(strchr(out, '\n'), out + strlen(out) - 1);
	assert_int_equal(out[strlen(out) - 2], '}');
	free(out);
}

static void test_safety_json(void **state)
{
	(void)state;
	pamhil_ServerStatus st;
	memset(&st, 0, sizeof st);
	st.safety_state = pamhil_SAFETY_NORMAL;
	st.safety_cause = pamhil_CAUSE_NONE;
	char *out = capture(safety_json, &st, NULL);
	assert_string_equal(out, "{\"state\":\"normal\",\"cause\":\"none\",\"trips\":0,"
				 "\"last_event\":null}\n");
	free(out);
	pamhil_SafetyEvent ev;
	memset(&ev, 0, sizeof ev);
	ev.to_state = pamhil_SAFETY_TRIPPED;
	ev.cause = pamhil_CAUSE_LOAD_SEPARATION;
	ev.actions = pamhil_ACTION_DAMPER | pamhil_ACTION_BLOCK_COMMANDS;
	ev.fault_time_s = 3.0;
	st.safety_state = pamhil_SAFETY_TRIPPED;
	st.safety_cause = pamhil_CAUSE_LOAD_SEPARATION;
	out = capture(safety_json, &st, &ev);
	assert_non_null(strstr(out, "{\"state\":\"tripped\",\"cause\":\"load_separation\""));
	assert_non_null(strstr(out, "\"damper\":true"));
	assert_non_null(strstr(out, "\"valve_hold\":false"));
	assert_non_null(strstr(out, "\"block_commands\":true"));
	assert_non_null(strstr(out, "\"fault_time_s\":3"));
	free(out);
}

/* a session as DDS would have filled it: the newest status, events seq 1..n
 * (odd: a trip, even: its reset) */
static void fake_session(struct pamctl_session *s, uint64_t trips, int32_t state, uint64_t n)
{
	memset(s, 0, sizeof *s);
	s->have_status = true;
	s->status.safety_trips = trips;
	s->status.safety_state = state;
	for (uint64_t seq = 1; seq <= n; seq++) {
		pamhil_SafetyEvent *ev = &s->events[s->events_received++ % PAMCTL_EVENT_RING];
		memset(ev, 0, sizeof *ev);
		ev->seq = seq;
		ev->from_state = seq % 2 ? pamhil_SAFETY_NORMAL : pamhil_SAFETY_TRIPPED;
		ev->to_state = seq % 2 ? pamhil_SAFETY_TRIPPED : pamhil_SAFETY_NORMAL;
	}
}

static void test_events_complete(void **state)
{
	(void)state;
	const int32_t N = pamhil_SAFETY_NORMAL, T = pamhil_SAFETY_TRIPPED;
	struct pamctl_session s;
	memset(&s, 0, sizeof s);
	assert_true(pamctl_session_events_complete(&s)); /* no status: nothing to wait for */
	fake_session(&s, 0, N, 0);
	assert_true(pamctl_session_events_complete(&s)); /* never tripped */
	fake_session(&s, 1, T, 0);
	assert_false(pamctl_session_events_complete(&s)); /* history not in yet */
	fake_session(&s, 1, T, 1);
	assert_true(pamctl_session_events_complete(&s));
	fake_session(&s, 3, T, 4);
	assert_false(pamctl_session_events_complete(&s)); /* the 3rd trip not in yet */
	fake_session(&s, 3, T, 5);
	assert_true(pamctl_session_events_complete(&s));
	fake_session(&s, 3, N, 6);
	assert_true(pamctl_session_events_complete(&s)); /* after the reset */
	fake_session(&s, 3, N, 5);
	assert_false(pamctl_session_events_complete(&s)); /* the reset's event not in yet */
	/* a status older than the newest event: wait for the next status */
	fake_session(&s, 0, N, 1);
	assert_false(pamctl_session_events_complete(&s));
	fake_session(&s, 2, T, 4);
	assert_false(pamctl_session_events_complete(&s));
	/* more events than the ring holds: the newest counts */
	fake_session(&s, 100, T, 199);
	assert_true(pamctl_session_events_complete(&s));
	assert_int_equal(pamctl_session_last_event(&s)->seq, 199);
}

static void test_json_string_escaping(void **state)
{
	(void)state;
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	struct pamctl_json j;
	pamctl_json_begin(&j, f);
	pamctl_json_string(&j, "s", "a\"b\\c\n");
	pamctl_json_object(&j, "o");
	pamctl_json_i64(&j, "n", -3);
	pamctl_json_close(&j);
	pamctl_json_bool(&j, "b", false);
	pamctl_json_end(&j);
	fclose(f);
	assert_string_equal(buf, "{\"s\":\"a\\\"b\\\\c\\u000a\",\"o\":{\"n\":-3},\"b\":false}\n");
	free(buf);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_parse_double_bounds),
		cmocka_unit_test(test_parse_u64),
		cmocka_unit_test(test_parse_duration),
		cmocka_unit_test(test_scan_args),
		cmocka_unit_test(test_names_match_libraries),
		cmocka_unit_test(test_status_json),
		cmocka_unit_test(test_safety_json),
		cmocka_unit_test(test_events_complete),
		cmocka_unit_test(test_json_string_escaping),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
