/* test_bridge_codec.c - the bridge's JSON (bridge_codec.h): every field of
 * every topic is in its message and its schema, doubles read back bit for
 * bit through jansson (%.17g), non-finite ones are null, a ServerCommand's
 * arg is escaped into valid JSON, and the client decoder takes the fields a
 * client may set and names the field of every bad one. */
#include <jansson.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "bridge_codec.h"

static void test_state_roundtrip(void **state)
{
	(void)state;
	pamhil_PlantState s = {.rig_id = 7, .seq = UINT64_C(9007199254740993), .t_sim_s = 0.1 + 0.2,
			       .t_mono_ns = INT64_C(-5), .x_m = 1e-300, .v_m_s = -0.0, .a_m_s2 = NAN,
			       .pressure_MPa_gauge = INFINITY, .arm_position_m = 1.0 / 3.0, .valve_mode = -2,
			       .damper_engaged = true, .faults = 0xffffffffu, .last_valve_seq = UINT64_MAX};
	char big[BRIDGE_JSON_MAX];
	assert_true(bridge_encode(PAMHIL_TOPIC_PLANT_STATE, &s, big, sizeof big) > 0);
	/* valid JSON, but past jansson's int64: looked at as text */
	assert_non_null(strstr(big, "\"last_valve_seq\":18446744073709551615,"));
	s.last_valve_seq = INT64_MAX;
	char buf[BRIDGE_JSON_MAX];
	size_t len = bridge_encode(PAMHIL_TOPIC_PLANT_STATE, &s, buf, sizeof buf);
	assert_true(len > 0 && len == strlen(buf));
	json_error_t err;
	json_t *j = json_loads(buf, 0, &err);
	assert_non_null(j);
	assert_int_equal(json_object_size(j), 25);
	assert_true(json_real_value(json_object_get(j, "t_sim_s")) == 0.1 + 0.2);
	assert_true(json_real_value(json_object_get(j, "x_m")) == 1e-300);
	assert_true(json_real_value(json_object_get(j, "arm_position_m")) == 1.0 / 3.0);
	assert_true(json_is_null(json_object_get(j, "a_m_s2")));
	assert_true(json_is_null(json_object_get(j, "pressure_MPa_gauge")));
	assert_true(json_is_true(json_object_get(j, "damper_engaged")));
	assert_int_equal(json_integer_value(json_object_get(j, "seq")), 9007199254740993);
	assert_int_equal(json_integer_value(json_object_get(j, "valve_mode")), -2);
	assert_int_equal(json_integer_value(json_object_get(j, "t_mono_ns")), -5);
	json_decref(j);
	assert_int_equal(bridge_encode(PAMHIL_TOPIC_PLANT_STATE, &s, buf, 40), 0); /* too small */
}

static void test_every_topic_and_schema(void **state)
{
	(void)state;
	static union {
		pamhil_ServerStatus st;
		pamhil_SafetyEvent ev;
		pamhil_ServerCommand cmd;
		char bytes[2048];
	} zero;
	for (int t = 0; t < PAMHIL_TOPIC_COUNT; t++) {
		char buf[BRIDGE_JSON_MAX];
		size_t len = bridge_encode(t, &zero, buf, sizeof buf);
		assert_true(len > 0);
		json_t *msg = json_loads(buf, 0, NULL);
		char *schema_text = bridge_json_schema(t);
		json_t *schema = json_loads(schema_text, 0, NULL);
		assert_non_null(msg);
		assert_non_null(schema);
		json_t *props = json_object_get(schema, "properties");
		assert_int_equal(json_object_size(props), json_object_size(msg));
		const char *key;
		json_t *v;
		json_object_foreach(msg, key, v) assert_non_null(json_object_get(props, key));
		assert_string_equal(json_string_value(json_object_get(schema, "title")), bridge_schema_name(t));
		json_decref(msg);
		json_decref(schema);
		free(schema_text);
	}
	assert_int_equal(bridge_topic_by_name("pamhil_ServerStatus"), PAMHIL_TOPIC_SERVER_STATUS);
	assert_int_equal(bridge_topic_by_name("PlantState"), PAMHIL_TOPIC_PLANT_STATE);
	assert_int_equal(bridge_topic_by_name("pamhil_Nothing"), -1);
}

static void test_status_nested(void **state)
{
	(void)state;
	pamhil_ServerStatus st = {.rig_id = 1, .wake_latency = {1, 2, 3, 4.5, NAN}, .rejected = {[11] = 42}};
	char buf[BRIDGE_JSON_MAX];
	assert_true(bridge_encode(PAMHIL_TOPIC_SERVER_STATUS, &st, buf, sizeof buf) > 0);
	json_t *j = json_loads(buf, 0, NULL);
	assert_true(json_real_value(json_object_get(json_object_get(j, "wake_latency"), "p99_us")) == 4.5);
	assert_true(json_is_null(json_object_get(json_object_get(j, "wake_latency"), "max_us")));
	json_t *rej = json_object_get(j, "rejected");
	assert_int_equal(json_array_size(rej), pamhil_REJECT_COUNT);
	assert_int_equal(json_integer_value(json_array_get(rej, 11)), 42);
	json_decref(j);
}

static void test_command_arg_escaped(void **state)
{
	(void)state;
	pamhil_ServerCommand c = {.rig_id = 1, .kind = 1};
	const char arg[] = "/tmp/a\"b\\c\n\x01\xff\xc3\xa9.csv"; /* quote, backslash, controls, bad and good UTF-8 */
	memcpy(c.arg, arg, sizeof arg);
	char buf[BRIDGE_JSON_MAX];
	assert_true(bridge_encode(PAMHIL_TOPIC_SERVER_COMMAND, &c, buf, sizeof buf) > 0);
	json_t *j = json_loads(buf, 0, NULL);
	assert_non_null(j);
	assert_string_equal(json_string_value(json_object_get(j, "arg")), "/tmp/a\"b\\c\n\x01\xef\xbf\xbd\xc3\xa9.csv");
	json_decref(j);
	/* a surrogate (U+D800 as ED A0 80) and an overlong '/' are not UTF-8 either */
	const char bad[] = "x\xed\xa0\x80y\xc0\xafz";
	memset(c.arg, 0, sizeof c.arg);
	memcpy(c.arg, bad, sizeof bad);
	assert_true(bridge_encode(PAMHIL_TOPIC_SERVER_COMMAND, &c, buf, sizeof buf) > 0);
	assert_non_null(strstr(buf, "\"arg\":\"x\\ufffd\\ufffd\\ufffdy\\ufffd\\ufffdz\""));
	j = json_loads(buf, 0, NULL);
	assert_non_null(j);
	json_decref(j);
}

static void test_decode(void **state)
{
	(void)state;
	char msg[200];
	pamhil_ValveCommand v;
	const char *ok = "{\"mode\":3,\"u\":-0.25,\"seq\":99,\"rig_id\":4}";
	assert_int_equal(bridge_decode(PAMHIL_TOPIC_VALVE_COMMAND, ok, strlen(ok), 4, &v, msg, sizeof msg), 0);
	assert_int_equal(v.mode, 3);
	assert_true(v.u == -0.25);
	assert_int_equal(v.seq, 0); /* the bridge numbers */
	pamhil_Disturbance d;
	const char *dist = "{\"kind\":0}";
	assert_int_equal(bridge_decode(PAMHIL_TOPIC_DISTURBANCE, dist, strlen(dist), 1, &d, msg, sizeof msg), 0);
	assert_true(d.at_time_s == -1.0);
	static const struct {
		int topic;
		const char *json, *says;
	} bad[] = {
		{PAMHIL_TOPIC_VALVE_COMMAND, "{\"u\":0}", "ValveCommand.mode is missing"},
		{PAMHIL_TOPIC_VALVE_COMMAND, "{\"mode\":\"fill\"}", "ValveCommand.mode must be an integer"},
		{PAMHIL_TOPIC_VALVE_COMMAND, "{\"mode\":1e3}", "ValveCommand.mode must be an integer"},
		{PAMHIL_TOPIC_VALVE_COMMAND, "{\"mode\":4294967296}", "ValveCommand.mode must be an integer"},
		{PAMHIL_TOPIC_VALVE_COMMAND, "{\"mode\":1,\"u\":true}", "ValveCommand.u must be a number"},
		{PAMHIL_TOPIC_VALVE_COMMAND, "{\"mode\":1,\"rig_id\":2}", "rig_id must be the channel's rig 4"},
		{PAMHIL_TOPIC_VALVE_COMMAND, "{\"mode\":1,\"x\":2}", "has no field 'x'"},
		{PAMHIL_TOPIC_VALVE_COMMAND, "{\"mode\":1,\"mode\":2}", "not JSON"},
		{PAMHIL_TOPIC_VALVE_COMMAND, "[1]", "must be a JSON object"},
		{PAMHIL_TOPIC_VALVE_COMMAND, "{", "not JSON"},
		{PAMHIL_TOPIC_OPERATOR_INPUT, "{}", "OperatorInput.force_N is missing"},
		{PAMHIL_TOPIC_PLANT_STATE, "{}", "cannot be published"},
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		union {
			pamhil_ValveCommand v;
			pamhil_OperatorInput o;
			pamhil_Disturbance d;
		} u;
		msg[0] = '\0';
		assert_int_equal(bridge_decode(bad[i].topic, bad[i].json, strlen(bad[i].json), 4, &u, msg, sizeof msg), -1);
		if (strstr(msg, bad[i].says) == NULL)
			fail_msg("%s: '%s' does not say '%s'", bad[i].json, msg, bad[i].says);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_state_roundtrip),
		cmocka_unit_test(test_every_topic_and_schema),
		cmocka_unit_test(test_status_nested),
		cmocka_unit_test(test_command_arg_escaped),
		cmocka_unit_test(test_decode),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
