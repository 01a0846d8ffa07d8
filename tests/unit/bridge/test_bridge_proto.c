/* test_bridge_proto.c - what a client may send (bridge_proto.h), the
 * command line (bridge_args.h) and how a service call's reply is decided
 * (bridge_services.h): each from what pamhild would publish next. */
#include <jansson.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "bridge_args.h"
#include "bridge_proto.h"
#include "bridge_services.h"

static struct bridge_request req;

static int parse(const char *s, char *msg)
{
	return bridge_parse_text(s, strlen(s), &req, msg, 300);
}

static void test_text_ops(void **state)
{
	(void)state;
	char msg[300];
	assert_int_equal(parse("{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":3,\"channelId\":5},"
			       "{\"id\":4,\"channelId\":6,\"decimation\":10}]}", msg), 0);
	assert_int_equal(req.op, BRIDGE_OP_SUBSCRIBE);
	assert_int_equal(req.n, 2);
	assert_int_equal(req.u.subs[0].channel_id, 5);
	assert_int_equal(req.u.subs[0].decimation, 0);
	assert_int_equal(req.u.subs[1].decimation, 10);
	assert_int_equal(parse("{\"op\":\"unsubscribe\",\"subscriptionIds\":[3,4]}", msg), 0);
	assert_int_equal(req.u.ids[1], 4);
	assert_int_equal(parse("{\"op\":\"advertise\",\"channels\":[{\"id\":1,\"topic\":\"/rig2/pamhil_Disturbance\","
			       "\"encoding\":\"json\",\"schemaName\":\"x\"}]}", msg), 0);
	assert_string_equal(req.u.advs[0].topic, "/rig2/pamhil_Disturbance");
	assert_int_equal(parse("{\"op\":\"fetchAsset\",\"uri\":\"x\",\"requestId\":1}", msg), 0);
	assert_int_equal(req.op, BRIDGE_OP_UNSUPPORTED);
	static const struct {
		const char *in, *says;
	} bad[] = {
		{"nope", "malformed JSON"},
		{"42", "malformed JSON"},
		{"[42]", "must be a JSON object"},
		{"{\"op\":7}", "needs \"op\""},
		{"{\"op\":\"jump\"}", "unknown op 'jump'"},
		{"{\"op\":\"subscribe\"}", "'subscriptions' must be an array"},
		{"{\"op\":\"subscribe\",\"subscriptions\":[1]}", "subscriptions[0] must be an object"},
		{"{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":-1,\"channelId\":1}]}", "subscriptions[0].id must be"},
		{"{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":1}]}", "subscriptions[0].channelId must be"},
		{"{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":1,\"channelId\":1,\"decimation\":2000000}]}", "decimation"},
		{"{\"op\":\"unsubscribe\",\"subscriptionIds\":[\"a\"]}", "subscriptionIds[0] must be an integer"},
		{"{\"op\":\"advertise\",\"channels\":[{\"id\":1,\"topic\":\"\",\"encoding\":\"json\"}]}", "topic must be a string"},
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		msg[0] = '\0';
		assert_int_equal(parse(bad[i].in, msg), -1);
		if (strstr(msg, bad[i].says) == NULL)
			fail_msg("%s: '%s' does not say '%s'", bad[i].in, msg, bad[i].says);
	}
	char big[2000] = "{\"op\":\"unsubscribe\",\"subscriptionIds\":[";
	for (int i = 0; i < 65; i++)
		strcat(big, i ? ",1" : "1");
	strcat(big, "]}");
	assert_int_equal(parse(big, msg), -1); /* more than BRIDGE_MAX_ITEMS */
}

static void test_binary(void **state)
{
	(void)state;
	char msg[300];
	struct bridge_binary b;
	const unsigned char pub[] = {1, 2, 0, 0, 0, '{', '}'};
	assert_int_equal(bridge_parse_binary(pub, sizeof pub, &b, msg, sizeof msg), 0);
	assert_int_equal(b.channel_id, 2);
	assert_int_equal(b.payload_len, 2);
	const unsigned char call[] = {2, 5, 0, 0, 0, 9, 0, 0, 0, 4, 0, 0, 0, 'j', 's', 'o', 'n', '{', '}'};
	assert_int_equal(bridge_parse_binary(call, sizeof call, &b, msg, sizeof msg), 0);
	assert_int_equal(b.service_id, 5);
	assert_int_equal(b.call_id, 9);
	assert_string_equal(b.encoding, "json");
	assert_int_equal(b.payload_len, 2);
	const unsigned char nul[] = {2, 5, 0, 0, 0, 9, 0, 0, 0, 2, 0, 0, 0, 'j', 0};
	assert_int_equal(bridge_parse_binary(nul, sizeof nul, &b, msg, sizeof msg), -1);
	assert_int_equal(bridge_parse_binary(call, 12, &b, msg, sizeof msg), -1);
	assert_int_equal(bridge_parse_binary(call, 15, &b, msg, sizeof msg), -1); /* encoding cut */
	assert_int_equal(bridge_parse_binary(pub, 4, &b, msg, sizeof msg), -1);
	assert_int_equal(bridge_parse_binary(pub, 0, &b, msg, sizeof msg), -1);
	const unsigned char weird[] = {9};
	assert_int_equal(bridge_parse_binary(weird, 1, &b, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "0x09"));
}

static void test_decimate_topic(void **state)
{
	(void)state;
	char msg[300];
	uint32_t d[PAMHIL_TOPIC_COUNT] = {0};
	assert_int_equal(bridge_parse_decimate("PlantState:10,pamhil_ServerStatus:2", d, msg, sizeof msg), 0);
	assert_int_equal(d[PAMHIL_TOPIC_PLANT_STATE], 10);
	assert_int_equal(d[PAMHIL_TOPIC_SERVER_STATUS], 2);
	assert_int_equal(bridge_parse_decimate("5", d, msg, sizeof msg), 0);
	assert_int_equal(d[PAMHIL_TOPIC_PLANT_STATE], 5);
	assert_int_equal(bridge_parse_decimate("PlantState:0", d, msg, sizeof msg), -1);
	assert_int_equal(bridge_parse_decimate("Nothing:3", d, msg, sizeof msg), -1);
	assert_int_equal(bridge_parse_decimate("PlantState:-1", d, msg, sizeof msg), -1);
	uint32_t rig;
	int topic;
	assert_int_equal(bridge_parse_topic("/rig12/pamhil_ValveCommand", &rig, &topic, msg, sizeof msg), 0);
	assert_int_equal(rig, 12);
	assert_int_equal(topic, PAMHIL_TOPIC_VALVE_COMMAND);
	assert_int_equal(bridge_parse_topic("/rig/pamhil_ValveCommand", &rig, &topic, msg, sizeof msg), -1);
	assert_int_equal(bridge_parse_topic("/rig1/ValveCommand", &rig, &topic, msg, sizeof msg), -1);
	assert_int_equal(bridge_parse_topic("/rig-1/pamhil_ValveCommand", &rig, &topic, msg, sizeof msg), -1);
}

static void test_args(void **state)
{
	(void)state;
	struct bridge_opts o;
	char msg[300];
	char *ok[] = {"b", "--domain", "7", "--port", "9000", "--rig-id", "1", "--rig-id", "3", "--allow-publish",
		      "--decimate", "PlantState:10", "--queue-bytes", "65536", NULL};
	assert_int_equal(bridge_parse_args(14, ok, &o, msg, sizeof msg), 0);
	assert_int_equal(o.domain, 7);
	assert_int_equal(o.port, 9000);
	assert_int_equal(o.nrigs, 2);
	assert_true(o.allow_publish);
	assert_int_equal(o.decimate[PAMHIL_TOPIC_PLANT_STATE], 10);
	assert_int_equal(o.queue_bytes, 65536);
	char *defaults[] = {"b", NULL};
	assert_int_equal(bridge_parse_args(1, defaults, &o, msg, sizeof msg), 0);
	assert_int_equal(o.port, 8765);
	assert_false(o.allow_publish);
	assert_string_equal(o.bind, "127.0.0.1");
	static const struct {
		const char *a, *v, *says;
	} bad[] = {
		{"--port", "0", "--port '0'"}, {"--port", "70000", "[1, 65535]"}, {"--domain", "x", "--domain"},
		{"--rig-id", "-1", "--rig-id"}, {"--queue-bytes", "10", "[4096"}, {"--decimate", "Foo:1", "decimate"},
		{"--service-timeout", "0", "[0.1, 60]"}, {"--bogus", "1", "unknown option"},
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		char *argv[] = {"b", (char *)bad[i].a, (char *)bad[i].v, NULL};
		assert_int_equal(bridge_parse_args(3, argv, &o, msg, sizeof msg), -1);
		if (strstr(msg, bad[i].says) == NULL)
			fail_msg("%s %s: '%s' does not say '%s'", bad[i].a, bad[i].v, msg, bad[i].says);
	}
	char *twice[] = {"b", "--rig-id", "2", "--rig-id", "2", NULL};
	assert_int_equal(bridge_parse_args(5, twice, &o, msg, sizeof msg), -1);
	char *missing[] = {"b", "--port", NULL};
	assert_int_equal(bridge_parse_args(2, missing, &o, msg, sizeof msg), -1);
}

static const char *outcome(const char *reply)
{
	static char out[64];
	json_t *j = json_loads(reply, 0, NULL);
	snprintf(out, sizeof out, "%s%s", json_is_true(json_object_get(j, "ok")) ? "+" : "-",
		 json_string_value(json_object_get(j, "outcome")));
	json_decref(j);
	return out;
}

static void test_services(void **state)
{
	(void)state;
	struct bridge_rig_view v = {0};
	struct bridge_call c;
	pamhil_ServerCommand cmd;
	char out[1024], msg[300];
	/* no server known: answered at once, nothing to write */
	assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_SAFETY_RESET, 1, &v, NULL, 0, 0, 1000, &cmd, out,
					   sizeof out, msg, sizeof msg), 1);
	assert_string_equal(outcome(out), "-no_server");
	v.have_status = true;
	v.status = (pamhil_ServerStatus){.rig_id = 1, .seq = 10, .rate_hz = 1000, .safety_state = 1,
					 .safety_cause = 3, .safety_trips = 1};
	/* safety reset: refused from the third status on while still tripped */
	assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_SAFETY_RESET, 1, &v, (const unsigned char *)"{}", 2, 0,
					   1000, &cmd, out, sizeof out, msg, sizeof msg), 0);
	assert_int_equal(cmd.kind, pamhil_SERVER_SAFETY_RESET);
	v.status.seq = 12;
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 0);
	v.status.seq = 13;
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 1);
	assert_string_equal(outcome(out), "-refused");
	assert_non_null(strstr(out, "watchdog"));
	/* accepted: the next status is normal */
	assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_SAFETY_RESET, 1, &v, NULL, 0, 0, 1000, &cmd, out,
					   sizeof out, msg, sizeof msg), 0);
	v.status.seq = 14;
	v.status.safety_state = 0;
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 1);
	assert_string_equal(outcome(out), "+normal");
	/* timeout when nothing comes */
	assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_RECORD_STOP, 1, &v, NULL, 0, 0, 1000, &cmd, out,
					   sizeof out, msg, sizeof msg), 0);
	v.status.recording = true;
	assert_int_equal(bridge_call_poll(&c, &v, 999, out, sizeof out), 0);
	assert_int_equal(bridge_call_poll(&c, &v, 1000, out, sizeof out), 1);
	assert_string_equal(outcome(out), "-timeout");
	/* record start: the name goes into arg; pamhild's answer to its seq decides */
	const char *req = "{\"name\":\"x.csv\"}";
	assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_RECORD_START, 1, &v, (const unsigned char *)req,
					   strlen(req), 0, 1000, &cmd, out, sizeof out, msg, sizeof msg), 0);
	assert_string_equal(cmd.arg, "x.csv");
	bridge_call_sent(&c, 77);
	v.status.seq = 15;
	v.status.command_seq = 76; /* an earlier command's answer: not this one's */
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 0);
	v.status.seq = 16;
	v.status.command_seq = 77;
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 1);
	assert_string_equal(outcome(out), "+recording");
	/* refused: the reason in the response */
	assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_RECORD_START, 1, &v, (const unsigned char *)req,
					   strlen(req), 0, 1000, &cmd, out, sizeof out, msg, sizeof msg), 0);
	bridge_call_sent(&c, 78);
	v.status.seq = 17;
	v.status.command_seq = 78;
	v.status.command_status = -pamhil_REJECT_SERVER_COMMAND - 1;
	snprintf(v.status.command_reason, sizeof v.status.command_reason,
		 "a recording is running: x.csv (RECORD_START); RECORD_STOP first");
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 1);
	assert_string_equal(outcome(out), "-refused");
	json_t *j = json_loads(out, 0, NULL);
	assert_non_null(j);
	assert_string_equal(json_string_value(json_object_get(j, "reason")),
			    "a recording is running: x.csv (RECORD_START); RECORD_STOP first");
	assert_non_null(strstr(json_string_value(json_object_get(j, "message")), "(server_command)"));
	json_decref(j);
	v.status.command_status = 0;
	v.status.command_reason[0] = '\0';
	static const char *const bad_requests[] = {"{}", "{\"path\":\"/tmp/x.csv\"}", "{\"name\":3}",
						   "{\"name\":\"\"}", "[]", "{",
						   "{\"name\":\"x.csv\",\"path\":\"/x\"}"};
	for (size_t i = 0; i < sizeof bad_requests / sizeof bad_requests[0]; i++)
		assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_RECORD_START, 1, &v,
						   (const unsigned char *)bad_requests[i], strlen(bad_requests[i]),
						   0, 1000, &cmd, out, sizeof out, msg, sizeof msg), -1);
	/* plant reset: a state whose reset period is at or after the newest at the call */
	v.have_state = true;
	v.state = (pamhil_PlantState){.seq = 5000, .t_sim_s = 5.0};
	assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_PLANT_RESET, 1, &v, NULL, 0, 0, 1000, &cmd, out,
					   sizeof out, msg, sizeof msg), 0);
	v.state = (pamhil_PlantState){.seq = 5001, .t_sim_s = 5.001};
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 0);
	v.state = (pamhil_PlantState){.seq = 5003, .t_sim_s = 0.002};
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 1);
	assert_string_equal(outcome(out), "+plant_reset");
	/* rig mode: the server counts mode_range */
	assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_PLANT_RESET, 1, &v, NULL, 0, 0, 1000, &cmd, out,
					   sizeof out, msg, sizeof msg), 0);
	v.status.rejected[pamhil_REJECT_MODE_RANGE]++;
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 1);
	assert_string_equal(outcome(out), "-refused");
	/* lockstep: said at once */
	v.status.mode = pamhil_MODE_LOCKSTEP;
	assert_int_equal(bridge_call_begin(&c, BRIDGE_SVC_SAFETY_RESET, 1, &v, NULL, 0, 0, 1000, &cmd, out,
					   sizeof out, msg, sizeof msg), 0);
	assert_int_equal(bridge_call_poll(&c, &v, 1, out, sizeof out), 1);
	assert_string_equal(outcome(out), "+lockstep");
	assert_string_equal(pamhil_cause_name(2), "load_separation");
	assert_string_equal(pamhil_cause_name(99), "unknown");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_text_ops),
		cmocka_unit_test(test_binary),
		cmocka_unit_test(test_decimate_topic),
		cmocka_unit_test(test_args),
		cmocka_unit_test(test_services),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
