/* test_case_file.c - pamhil-test's case files (docs/testing.md): a file with
 * every key read to exact values, the defaults, every class of error as its
 * exact one-line message with line and column, the sweep's grid and random
 * expansion, --shard, and docs/testing.md's own example. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "case_file.h"
#include "case_sweep.h"
#include "pamhil.h"
#include "server_config.h"

#ifndef pamhil_FAULT_SENSOR_NOISE
#define pamhil_FAULT_SENSOR_NOISE 7
#endif

static struct test_case *cases;
static size_t n_cases;
static char err[1024];

static void free_cases(void)
{
	for (size_t i = 0; i < n_cases; i++)
		case_free(&cases[i]);
	free(cases);
	cases = NULL;
	n_cases = 0;
}

static int teardown(void **state)
{
	(void)state;
	free_cases();
	return 0;
}

static int parse_as(const char *name, const char *text)
{
	free_cases();
	err[0] = '\0';
	return case_file_parse(name, text, strlen(text), &cases, &n_cases, err, sizeof err);
}

static void parse_ok(const char *text)
{
	if (parse_as("t.yaml", text) != 0)
		fail_msg("refused: %s", err);
}

static const struct case_kv *kv(const struct case_kv *v, size_t n, const char *key)
{
	for (size_t i = 0; i < n; i++)
		if (strcmp(v[i].key, key) == 0)
			return &v[i];
	return NULL;
}

static void assert_kv(const struct case_kv *v, size_t n, const char *key, const char *value)
{
	const struct case_kv *e = kv(v, n, key);
	if (e == NULL)
		fail_msg("no key %s", key);
	assert_string_equal(e->value, value);
}

#define BASE "duration: 5\ncontroller: {command: c}\n"

/* ---- a file with every key ---- */

static const char full[] =
	"name: full-case\n"
	"suite: suite.A\n"
	"seed: 42\n"
	"duration: 10\n"
	"timeout: 30.5\n"
	"server:\n"
	"  mode: sim\n"
	"  rate: 500\n"
	"  plant: {m: 25, inertia: lever, p_S: \"0.5\", muscle: DMSP-20, n: 1.4}\n"
	"  safety: {watchdog_timeout_s: 0.2, actions.watchdog: \"damper,hold\", enabled: false,\n"
	"           safe_valve: \"prop:-0.5\"}\n"
	"  config: {state_decimation: 2, operator_force_max_N: 300, damper_always_on: true}\n"
	"  initial: {x: 0.1, pressure_MPa_gauge: 0.3}\n"
	"controller:\n"
	"  command: \"ctl --rig {rig_id} --domain {domain} --rate {rate} --t {duration} --seed {seed} --out {out} ${HOME}\"\n"
	"  rate: 250\n"
	"  stop_at: 9\n"
	"reference:\n"
	"  - {at: 0, hold: 0.5}\n"
	"  - {at: 1, ramp: {to: 0.7, duration: 0.5}}\n"
	"  - {at: 2, sine: {offset: 0.6, amplitude: -0.1, frequency: 2, phase: 1.5}}\n"
	"  - {at: 3, table: [[3, 0.6], [4, 0.8], [5.5, 0.2]]}\n"
	"reference_velocity: true\n"
	"operator_force:\n"
	"  - {at: 0.5, hold: -250}\n"
	"faults:\n"
	"  - {at: 1, kind: separate}\n"
	"  - {at: 1, kind: load, value: 12.5}\n"
	"  - {at: 2, kind: sensor-bias, channel: pressure, value: -0.02}\n"
	"  - {at: 2.5, kind: sensor-stuck, channel: position}\n"
	"  - {at: 3, kind: sensor-noise, channel: position, value: 0.001}\n"
	"  - {at: 4, kind: valve-stuck}\n"
	"  - {at: 5, kind: leak, value: 1e-5}\n"
	"  - {at: 6, kind: clear}\n"
	"expect:\n"
	"  - settle: {signal: x_m, value: 0.8, tolerance: 0.01, by: 2}\n"
	"  - overshoot: {max: 0.05, target: 0.7, from: 1, to: 2}\n"
	"  - rms_error: {max: 0.02}\n"
	"  - never: {signal: arm_velocity_m_s, above: 2, below: -2, abs_above: 2.5, from: 0, to: 10}\n"
	"  - trip: {cause: overspeed, within_ms: 5, fault: 1}\n"
	"  - no_trip: {from: 0, to: 0.9}\n"
	"  - no_rejected: {}\n"
	"  - watchdog: {slack_ms: 3}\n"
	"  - value: {signal: load_kg, at: 3.5, min: 34.9, max: 35.1}\n"
	"  - peak: {signal: tracking_error_m, abs: true, from: 3, to: 4, max: 3.0}\n"
	"  - {name: holds-high, settle: {tolerance: 0.02, by: 1.5}}\n"
	"  - settle: {tolerance: 0.1, by: 9}\n"
	"  - no_trip:\n";

static void test_full(void **state)
{
	(void)state;
	assert_int_equal(parse_as("dir/x.yaml", full), 0);
	assert_int_equal(n_cases, 1);
	const struct test_case *c = &cases[0];
	assert_string_equal(c->file, "dir/x.yaml");
	assert_string_equal(c->name, "full-case");
	assert_string_equal(c->suite, "suite.A");
	assert_true(c->seed == 42);
	assert_true(c->duration_s == 10.0 && c->timeout_s == 30.5);
	assert_int_equal(c->mode, CASE_MODE_SIM);
	assert_true(c->rate_hz == 500.0);

	assert_int_equal(c->n_plant, 5);
	assert_kv(c->plant, c->n_plant, "m", "25");
	assert_kv(c->plant, c->n_plant, "inertia", "lever");
	assert_kv(c->plant, c->n_plant, "p_S", "0.5");
	assert_kv(c->plant, c->n_plant, "muscle", "DMSP-20");
	assert_kv(c->plant, c->n_plant, "n", "1.4");
	assert_string_equal(c->plant[0].key, "m"); /* in file order, with positions */
	assert_int_equal(c->plant[0].line, 9);
	assert_int_equal(c->plant[0].column, 11);
	assert_int_equal(c->n_safety, 4);
	assert_kv(c->safety, c->n_safety, "watchdog_timeout_s", "0.2");
	assert_kv(c->safety, c->n_safety, "actions.watchdog", "damper,hold");
	assert_kv(c->safety, c->n_safety, "enabled", "false");
	assert_kv(c->safety, c->n_safety, "safe_valve", "prop:-0.5");
	assert_int_equal(c->n_server, 3);
	assert_kv(c->server, c->n_server, "state_decimation", "2");
	assert_kv(c->server, c->n_server, "operator_force_max_N", "300");
	assert_kv(c->server, c->n_server, "damper_always_on", "true");
	assert_true(c->initial_x_m == 0.1 && c->initial_pressure_MPa_gauge == 0.3);

	assert_false(c->controller.attach);
	assert_string_equal(c->controller.command,
			    "ctl --rig {rig_id} --domain {domain} --rate {rate} --t {duration} "
			    "--seed {seed} --out {out} ${HOME}");
	assert_true(c->controller.rate_hz == 250.0 && c->controller.stop_at_s == 9.0);

	const struct profile *r = &c->reference;
	assert_int_equal(r->n, 4);
	assert_int_equal(r->seg[0].kind, PROFILE_HOLD);
	assert_true(r->seg[0].at_s == 0.0 && r->seg[0].value == 0.5);
	assert_int_equal(r->seg[1].kind, PROFILE_RAMP);
	assert_true(r->seg[1].at_s == 1.0 && r->seg[1].to == 0.7 && r->seg[1].duration_s == 0.5);
	assert_int_equal(r->seg[2].kind, PROFILE_SINE);
	assert_true(r->seg[2].offset == 0.6 && r->seg[2].amplitude == -0.1 &&
		    r->seg[2].frequency_hz == 2.0 && r->seg[2].phase_rad == 1.5);
	assert_int_equal(r->seg[3].kind, PROFILE_TABLE);
	assert_int_equal(r->seg[3].n_points, 3);
	assert_true(r->seg[3].t_s[2] == 5.5 && r->seg[3].v[2] == 0.2 && r->seg[3].v[1] == 0.8);
	assert_true(c->reference_velocity);
	assert_int_equal(c->operator_force.n, 1);
	assert_true(c->operator_force.seg[0].value == -250.0); /* within operator_force_max_N = 300 */

	assert_int_equal(c->n_faults, 8);
	const struct case_fault *f = c->faults;
	assert_int_equal(f[0].kind, pamhil_FAULT_LOAD_SEPARATION);
	assert_int_equal(f[1].kind, pamhil_FAULT_LOAD_CHANGE);
	assert_true(f[1].value == 12.5);
	assert_int_equal(f[2].kind, pamhil_FAULT_SENSOR_BIAS);
	assert_int_equal(f[2].channel, pamhil_SENSOR_PRESSURE);
	assert_true(f[2].value == -0.02 * 1e6); /* MPa in the file, Pa inside */
	assert_int_equal(f[3].kind, pamhil_FAULT_SENSOR_STUCK);
	assert_int_equal(f[3].channel, pamhil_SENSOR_POSITION);
	assert_int_equal(f[4].kind, pamhil_FAULT_SENSOR_NOISE);
	assert_true(f[4].value == 0.001 && f[4].channel == pamhil_SENSOR_POSITION);
	assert_int_equal(f[5].kind, pamhil_FAULT_VALVE_STUCK);
	assert_int_equal(f[6].kind, pamhil_FAULT_LEAK);
	assert_true(f[6].value == 1e-5);
	assert_int_equal(f[7].kind, pamhil_FAULT_CLEAR);
	assert_true(f[7].at_s == 6.0);
	assert_int_equal(f[7].line, 34);
	assert_int_equal(f[7].column, 5);

	assert_int_equal(c->sweep.kind, SWEEP_NONE);
	assert_int_equal(c->n_expect, 13);
	const struct expectation *e = c->expect;
	assert_int_equal(e[0].kind, EXPECT_SETTLE);
	assert_string_equal(e[0].name, "settle");
	assert_string_equal(e[0].signal, "x_m");
	assert_true(e[0].value == 0.8 && e[0].tolerance == 0.01 && e[0].by_s == 2.0);
	assert_int_equal(e[1].kind, EXPECT_OVERSHOOT);
	assert_true(e[1].max == 0.05 && e[1].target == 0.7 && e[1].from_s == 1.0 && e[1].to_s == 2.0);
	assert_string_equal(e[1].signal, "arm_position_m");
	assert_int_equal(e[2].kind, EXPECT_RMS_ERROR);
	assert_true(e[2].max == 0.02 && isnan(e[2].from_s) && isnan(e[2].to_s));
	assert_int_equal(e[3].kind, EXPECT_NEVER);
	assert_true(e[3].above == 2.0 && e[3].below == -2.0 && e[3].abs_above == 2.5);
	assert_int_equal(e[4].kind, EXPECT_TRIP);
	assert_int_equal(e[4].cause, pamhil_CAUSE_OVERSPEED);
	assert_true(e[4].within_ms == 5.0);
	assert_int_equal(e[4].fault_index, 1);
	assert_int_equal(e[5].kind, EXPECT_NO_TRIP);
	assert_true(e[5].from_s == 0.0 && e[5].to_s == 0.9);
	assert_int_equal(e[6].kind, EXPECT_NO_REJECTED);
	assert_int_equal(e[7].kind, EXPECT_WATCHDOG);
	assert_true(e[7].slack_ms == 3.0);
	assert_int_equal(e[8].kind, EXPECT_VALUE);
	assert_string_equal(e[8].signal, "load_kg");
	assert_true(e[8].at_s == 3.5 && e[8].min == 34.9 && e[8].max == 35.1);
	assert_int_equal(e[9].kind, EXPECT_PEAK);
	assert_string_equal(e[9].signal, "tracking_error_m");
	assert_true(e[9].abs && e[9].max == 3.0 && isnan(e[9].min));
	assert_string_equal(e[10].name, "holds-high");
	assert_true(isnan(e[10].value)); /* the reference at the end */
	assert_string_equal(e[11].name, "settle#2");
	assert_string_equal(e[12].name, "no_trip#2");
	assert_int_equal(e[12].kind, EXPECT_NO_TRIP);
	assert_int_equal(e[12].line, 48);
	assert_int_equal(e[12].column, 5);
}

/* ---- defaults ---- */

static void test_defaults(void **state)
{
	(void)state;
	assert_int_equal(parse_as("cases/my-case.v2.yaml", "duration: 2\ncontroller: {command: c}\n"), 0);
	assert_int_equal(n_cases, 1);
	const struct test_case *c = &cases[0];
	assert_string_equal(c->name, "my-case.v2"); /* the file's stem */
	assert_string_equal(c->suite, "my-case.v2");
	assert_true(c->seed == 1);
	assert_true(c->timeout_s == 60.0); /* max(60, 20 duration) */
	assert_int_equal(c->mode, CASE_MODE_LOCKSTEP);
	assert_true(c->rate_hz == 1000.0);
	assert_int_equal(c->n_plant + c->n_safety + c->n_server, 0);
	assert_true(isnan(c->initial_x_m) && isnan(c->initial_pressure_MPa_gauge));
	assert_false(c->controller.attach);
	assert_true(c->controller.rate_hz == 1000.0); /* the server's */
	assert_true(isnan(c->controller.stop_at_s));
	assert_int_equal(c->reference.n + c->operator_force.n, 0);
	assert_false(c->reference_velocity);
	assert_int_equal(c->n_faults + c->n_expect, 0);

	parse_ok("duration: 10\nserver: {rate: 200}\ncontroller: {attach: true}\n"
		 "faults: [{at: 1, kind: clear}]\n"
		 "expect:\n  - trip: {cause: watchdog, within_ms: 1}\n  - settle: {tolerance: 1, by: 0}\n"
		 "  - {no_trip: }\n");
	c = &cases[0];
	assert_true(c->timeout_s == 200.0);
	assert_true(c->controller.attach && c->controller.command == NULL);
	assert_true(c->controller.rate_hz == 200.0);
	assert_int_equal(c->expect[0].fault_index, 0);
	assert_string_equal(c->expect[1].signal, "arm_position_m");
	assert_true(isnan(c->expect[1].value));
	assert_int_equal(c->expect[2].kind, EXPECT_NO_TRIP);

	/* '' in single quotes is one quote */
	parse_ok("duration: 1\ncontroller: {command: 'it''s ''{rate}'''}\n");
	assert_string_equal(cases[0].controller.command, "it's '{rate}'");
	parse_ok("duration: 1\ncontroller: {command: ''''}\n");
	assert_string_equal(cases[0].controller.command, "'");

	/* a watchdog's slack defaults to one period */
	parse_ok("duration: 3\nserver: {rate: 250}\ncontroller: {command: c, stop_at: 1}\n"
		 "expect: [{watchdog: {}}]\n");
	assert_true(cases[0].expect[0].slack_ms == 4.0);
}

/* ---- errors: every class, the exact message ---- */

struct bad {
	const char *text;
	const char *msg;
};

static const struct bad bad_files[] = {
	/* libfyaml's own errors, in the same one-line form */
	{"duration: [1, 2\n", "t.yaml:2:1: yaml: flow sequence without a closing bracket"},
	{"duration: 1\n\tcontroller: c\n", "t.yaml:1:11: yaml: invalid multiline plain key"},
	{"\tduration: 1\n", "t.yaml:1:1: yaml: invalid tab as indendation in a mapping"},
	{BASE "---\nduration: 1\n", "t.yaml:3:1: yaml: a second document (one case per file)"},
	{"duration: &d 5\n", "t.yaml:1:14: yaml: anchors (&name) are not supported"},
	{BASE "seed: !!int 5\n", "t.yaml:3:13: yaml: tags (!name) are not supported"},
	{"x: &a 1\ny: *a\n", "t.yaml:1:7: yaml: anchors (&name) are not supported"},
	{"x: *a\n", "t.yaml:1:5: yaml: aliases (*name) are not supported"},
	{"duration: 1\x01\n", "t.yaml:1:12: yaml: a control character (0x01)"},
	{"duration: 1\ncontroller: {command: \"caf\xc3\xa9 \xe9\"}\n",
	 "t.yaml:2:29: yaml: not UTF-8 text (byte 0xe9)"},
	{"%d \xff\n", "t.yaml:1:4: yaml: not UTF-8 text (byte 0xff)"}, /* libfyaml would loop */
	{"duration: \xc0\xb1\n", "t.yaml:1:11: yaml: not UTF-8 text (byte 0xc0)"}, /* overlong */
	{"duration: 1\ncontroller: {command: 'a''\n  b'}\n",
	 "t.yaml:2:23: yaml: a '' inside single quotes over several lines: write the string on one "
	 "line or in double quotes"},
	/* the shape */
	{"", "t.yaml:1:1: duration: required: a number in (0, 3600] s"},
	{"- 1\n", "t.yaml:1:1: case: a mapping of name, suite, seed, duration, timeout, server, "
		  "controller, reference, reference_velocity, operator_force, faults, sweep, expect, "
		  "got a sequence"},
	{BASE "duration: 6\n", "t.yaml:3:1: duration: given twice (first at line 1)"},
	{BASE "? [a]\n: 1\n", "t.yaml:3:3: case: a key of [A-Za-z0-9._-], 1 to 64 characters, got a sequence"},
	{"{'': 1}\n", "t.yaml:1:2: case: a key of [A-Za-z0-9._-], 1 to 64 characters, got '' (quoted)"},
	{BASE "server:\n  plant: {\"m: \": 1}\n",
	 "t.yaml:4:11: server.plant: a key of [A-Za-z0-9._-], 1 to 64 characters, got 'm: ' (quoted)"},
	/* unknown keys */
	{BASE "duratoin: 6\n", "t.yaml:3:1: duratoin: unknown key (name, suite, seed, duration, "
			       "timeout, server, controller, reference, reference_velocity, "
			       "operator_force, faults, sweep, expect)"},
	{BASE "server: {rat: 100}\n",
	 "t.yaml:3:10: server.rat: unknown key (mode, rate, plant, safety, config, initial)"},
	{BASE "server:\n  plant: {mass: 3}\n",
	 "t.yaml:4:11: server.plant.mass: unknown key (`pamsim params` lists the names)"},
	{BASE "server:\n  safety: {watchdog_timeout: 1}\n",
	 "t.yaml:4:12: server.safety.watchdog_timeout: unknown key (`pamhild --describe-config` "
	 "lists the [safety] keys)"},
	{BASE "server:\n  config: {rate_hz: 100}\n",
	 "t.yaml:4:12: server.config.rate_hz: set by the case itself (server.mode, server.rate, "
	 "duration; the runner sets rig_id)"},
	{BASE "server:\n  config: {cpu: 1}\n",
	 "t.yaml:4:12: server.config.cpu: unknown key (overrun_policy, status_hz, state_decimation, "
	 "command_max_age_ms, operator_force_max_N, damper_always_on)"},
	{BASE "expect:\n  - settle: {tolerance: 1, by: 1, max: 2}\n",
	 "t.yaml:4:35: expect[0].settle.max: unknown key (signal, value, tolerance, by)"},
	/* wrong types */
	{"duration: abc\ncontroller: {command: c}\n",
	 "t.yaml:1:11: duration: a number in (0, 3600] s, got abc"},
	{BASE "server: {rate: \"1000\"}\n",
	 "t.yaml:3:16: server.rate: a number in [100, 10000] Hz, got '1000' (quoted)"},
	{BASE "server: {rate: 0x400}\n",
	 "t.yaml:3:16: server.rate: a number in [100, 10000] Hz, got 0x400"},
	{BASE "server: 5\n", "t.yaml:3:9: server: a mapping of mode, rate, plant, safety, config, "
			     "initial, got 5"},
	{BASE "reference: {at: 1}\n",
	 "t.yaml:3:12: reference: a sequence of segments {at: T, hold|ramp|sine|table: ...}, got a mapping"},
	{BASE "seed: -1\n", "t.yaml:3:7: seed: an integer in [0, 9223372036854775807], got -1"},
	{BASE "seed: 9223372036854775808\n",
	 "t.yaml:3:7: seed: an integer in [0, 9223372036854775807], got 9223372036854775808"},
	{BASE "reference_velocity: yes\n", "t.yaml:3:21: reference_velocity: true or false, got yes"},
	{BASE "server:\n  plant: {muscle: \"a;b\"}\n",
	 "t.yaml:4:19: server.plant.muscle: a number or a word on one line, without ';' or blanks "
	 "at the ends, got 'a;b' (quoted)"},
	{BASE "server:\n  plant: {m: [1]}\n",
	 "t.yaml:4:14: server.plant.m: a number or a word on one line, without ';' or blanks at the "
	 "ends, got a sequence"},
	{BASE "server: {mode: rig}\n", "t.yaml:3:16: server.mode: one of lockstep, sim, got rig"},
	/* out of range */
	{"duration: 0\ncontroller: {command: c}\n",
	 "t.yaml:1:11: duration: a number in (0, 3600] s, got 0"},
	{BASE "server: {rate: 50}\n",
	 "t.yaml:3:16: server.rate: a number in [100, 10000] Hz, got 50"},
	{BASE "timeout: 1e400\n", "t.yaml:3:10: timeout: a number in (0, 86400] s, got 1e400"},
	/* the bound is the plant's: max_contraction L0 (0.25 x 1.4 m for Table 5) */
	{BASE "server:\n  initial: {x: 0.5}\n",
	 "t.yaml:4:16: server.initial.x: a number in [0, 0.35] m, got 0.5"},
	{BASE "server:\n  plant: {L0: 2}\n  initial: {x: 0.6}\n",
	 "t.yaml:5:16: server.initial.x: a number in [0, 0.5] m, got 0.6"},
	{BASE "server:\n  plant: {p_S: 0.4}\n  initial: {pressure_MPa_gauge: 0.5}\n",
	 "t.yaml:5:33: server.initial.pressure_MPa_gauge: a number in [0, 0.4] MPa gauge, got 0.5"},
	/* pamhild's values, refused at check time by its own schema (libpamconfig) */
	{BASE "server: {plant: {m: -5}}\n",
	 "t.yaml:3:21: server.plant.m: [plant] m = -5 kg: must be in [0, 10000] kg"},
	{BASE "server:\n  safety: {watchdog_timeout_s: 100}\n",
	 "t.yaml:4:32: server.safety.watchdog_timeout_s: [safety] safety.watchdog_timeout_s = \"100\": "
	 "must be a number in (0, 60] s"},
	{BASE "server:\n  config: {overrun_policy: late}\n",
	 "t.yaml:4:28: server.config.overrun_policy: [server] overrun_policy = 'late': must be one "
	 "of skip|catch-up"},
	{BASE "server:\n  plant: {inertia: heavy}\n",
	 "t.yaml:4:20: server.plant.inertia: [plant] inertia = 'heavy': must be one of paper, printed, lever"},
	{"duration: 5\ncontroller: {command: c, stop_at: 6}\n",
	 "t.yaml:2:35: controller.stop_at: a number in [0, 5] s (the duration), got 6"},
	{BASE "faults:\n  - {at: 1, kind: load, value: 2000}\n",
	 "t.yaml:4:32: faults[0].value: a number in [0, 1000] kg, got 2000"},
	{BASE "faults:\n  - {at: 1, kind: sensor-bias, channel: pressure, value: 2}\n",
	 "t.yaml:4:58: faults[0].value: a number in [-1, 1] MPa, got 2"},
	{BASE "operator_force:\n  - {at: 0, hold: 250}\n",
	 "t.yaml:4:19: operator_force[0].hold: a number in [-200, 200] N (operator_force_max_N), got 250"},
	{BASE "reference:\n  - {at: 6, hold: 1}\n",
	 "t.yaml:4:10: reference[0].at: a number in [0, 5] s (the duration), got 6"},
	{BASE "reference:\n  - {at: 0, sine: {offset: 1.5, amplitude: 0.6, frequency: 1}}\n",
	 "t.yaml:4:19: reference[0].sine: offset +- amplitude within [0, 2] m, got [0.9, 2.1]"},
	{BASE "reference:\n  - {at: 0, sine: {offset: 1, amplitude: 0.1, frequency: 600}}\n",
	 "t.yaml:4:58: reference[0].sine.frequency: a number in [0, 500] Hz (half the rate), got 600"},
	{BASE "expect:\n  - overshoot: {max: 1, from: 3, to: 2}\n",
	 "t.yaml:4:38: expect[0].overshoot.to: at or after from = 3 s, got 2"},
	{BASE "expect:\n  - value: {at: 1, min: 2, max: 1}\n",
	 "t.yaml:4:33: expect[0].value.max: at least min = 2, got 1"},
	/* missing required keys */
	{"controller: {command: c}\n", "t.yaml:1:1: duration: required: a number in (0, 3600] s"},
	{"duration: 5\n", "t.yaml:1:1: controller: required: a mapping with command (or attach: true)"},
	{"duration: 5\ncontroller: {rate: 100}\n",
	 "t.yaml:2:13: controller.command: required: a string (or attach: true)"},
	{BASE "reference:\n  - {at: 0, ramp: {duration: 1}}\n",
	 "t.yaml:4:19: reference[0].ramp.to: required: a number in [0, 2] m"},
	{BASE "reference:\n  - {hold: 1}\n",
	 "t.yaml:4:5: reference[0].at: required: a number in [0, 5] s (the duration)"},
	{BASE "expect:\n  - settle: {by: 1}\n",
	 "t.yaml:4:13: expect[0].settle.tolerance: required: a number > 0"},
	{BASE "expect:\n  - settle:\n",
	 "t.yaml:4:5: expect[0].settle.tolerance: required: a number > 0"},
	{BASE "faults:\n  - {at: 1, kind: sensor-bias, value: 1}\n",
	 "t.yaml:4:5: faults[0].channel: required: pressure or position"},
	{BASE "faults:\n  - {at: 1}\n",
	 "t.yaml:4:5: faults[0].kind: required: a fault kind (pamctl disturb's words)"},
	{BASE "expect:\n  - never: {from: 1}\n",
	 "t.yaml:4:12: expect[0].never: one or more of above, below, abs_above"},
	{BASE "expect:\n  - peak: {abs: true}\n", "t.yaml:4:11: expect[0].peak: min, max or both"},
	/* order */
	{BASE "reference:\n  - {at: 1, hold: 0.5}\n  - {at: 0.5, hold: 0.6}\n",
	 "t.yaml:5:10: reference[1].at: after the previous segment's 1 s (segments in increasing at), "
	 "got 0.5"},
	{BASE "reference:\n  - {at: 1, hold: 0.5}\n  - {at: 1, hold: 0.6}\n",
	 "t.yaml:5:10: reference[1].at: after the previous segment's 1 s (segments in increasing at), "
	 "got 1"},
	{BASE "faults:\n  - {at: 2, kind: clear}\n  - {at: 1, kind: clear}\n",
	 "t.yaml:5:10: faults[1].at: not before the previous fault's 2 s (faults in order of at), got 1"},
	{BASE "reference:\n  - {at: 0, table: [[0, 1], [2, 1], [1, 1]]}\n",
	 "t.yaml:4:37: reference[0].table[2]: t after the previous point's 2 s (increasing t), got 1"},
	/* names */
	{BASE "name: a b\n",
	 "t.yaml:3:7: name: a name of [A-Za-z0-9._-], 1 to 64 characters, got a b"},
	{BASE "suite: sssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssss\n",
	 "t.yaml:3:8: suite: a name of [A-Za-z0-9._-], 1 to 64 characters, got "
	 "ssssssssssssssssssssssssssssssssssssssss..."},
	{BASE "expect:\n  - {name: \"my check\", no_trip: {}}\n",
	 "t.yaml:4:12: expect[0].name: a name of [A-Za-z0-9._-], 1 to 64 characters, got 'my check' "
	 "(quoted)"},
	{BASE "expect:\n  - no_trip: {}\n  - {name: no_trip, no_rejected: {}}\n",
	 "t.yaml:5:5: expect[1]: a name other than expect[0]'s 'no_trip'"},
	{BASE "expect:\n  - value: {signal: speed, at: 1, min: 0}\n",
	 "t.yaml:4:21: expect[0].value.signal: a recording column (docs/topics.md), "
	 "reference_position_m or tracking_error_m, got speed"},
	{BASE "faults:\n  - {at: 1, kind: explode}\n",
	 "t.yaml:4:19: faults[0].kind: one of separate, load, sensor-bias, sensor-stuck, sensor-noise, "
	 "valve-stuck, leak, clear, got explode"},
	{BASE "faults:\n  - {at: 1, kind: separate}\nexpect:\n  - trip: {cause: boom, within_ms: 1}\n",
	 "t.yaml:6:19: expect[0].trip.cause: a trip cause (overspeed, load_separation, watchdog, ...), "
	 "got boom"},
	{"duration: 5\ncontroller: {command: \"run {dommain}\"}\n",
	 "t.yaml:2:23: controller.command: unknown placeholder {dommain} (rig_id, domain, rate, "
	 "duration, seed, out, examples, security)"},
	/* a segment's forms, an expectation's kinds */
	{BASE "reference:\n  - {at: 1}\n", "t.yaml:4:5: reference[0]: one of hold, ramp, sine, table"},
	{BASE "reference:\n  - {at: 1, hold: 0.5, ramp: {to: 1, duration: 1}}\n",
	 "t.yaml:4:24: reference[0].ramp: one of hold, ramp, sine, table per segment, not both hold "
	 "and ramp"},
	{BASE "expect:\n  - {name: x}\n",
	 "t.yaml:4:5: expect[0]: one of settle, overshoot, rms_error, never, trip, no_trip, "
	 "no_rejected, watchdog, value, peak"},
	{BASE "expect:\n  - {no_trip: {}, no_rejected: {}}\n",
	 "t.yaml:4:19: expect[0].no_rejected: one kind per expectation, not both no_trip and "
	 "no_rejected"},
	/* what a kind needs */
	{BASE "faults:\n  - {at: 1, kind: separate, value: 1}\n",
	 "t.yaml:4:29: faults[0].value: separate takes no value"},
	{BASE "faults:\n  - {at: 1, kind: leak, channel: position, value: 1e-6}\n",
	 "t.yaml:4:25: faults[0].channel: leak takes no channel"},
	{BASE "expect:\n  - trip: {cause: watchdog, within_ms: 1}\n",
	 "t.yaml:4:11: expect[0].trip: needs a fault in faults to trip on (there is none)"},
	{BASE "faults: [{at: 1, kind: clear}]\nexpect:\n  - trip: {cause: watchdog, within_ms: 1, fault: 1}\n",
	 "t.yaml:5:50: expect[0].trip.fault: an integer in [0, 0], got 1"},
	{BASE "expect:\n  - watchdog: {}\n",
	 "t.yaml:4:15: expect[0].watchdog: needs controller.stop_at (the watchdog trips after the "
	 "controller stops)"},
	{"duration: 5\ncontroller: {attach: true, command: c}\n",
	 "t.yaml:2:37: controller.command: not with attach: true (the runner starts nothing)"},
	/* sweeps */
	{BASE "sweep: {grid: {mass: [1, 2]}}\n",
	 "t.yaml:3:16: sweep.grid.mass: a numeric [plant] name (`pamsim params` lists them)"},
	{BASE "sweep: {grid: {inertia: [1, 2]}}\n",
	 "t.yaml:3:16: sweep.grid.inertia: a numeric [plant] name (`pamsim params` lists them)"},
	{BASE "sweep: {grid: {K: [1, 0]}}\n", "t.yaml:3:23: sweep.grid.K[1]: a number in (0, 100], got 0"},
	{BASE "sweep: {grid: {m: [1]}, random: {draws: 2, params: {m: [1, 2]}}}\n",
	 "t.yaml:3:8: sweep: exactly one of grid, random"},
	{BASE "sweep: {}\n", "t.yaml:3:8: sweep: exactly one of grid, random"},
	{BASE "sweep: {grid: {m: [1, 1.0000001]}}\n",
	 "t.yaml:3:23: sweep.grid.m[1]: a value other than the earlier 1 (case names print %g)"},
	{BASE "sweep: {random: {draws: 0, params: {m: [1, 2]}}}\n",
	 "t.yaml:3:25: sweep.random.draws: an integer in [1, 10000], got 0"},
	{BASE "sweep: {random: {draws: 3, params: {m: [2, 2]}}}\n",
	 "t.yaml:3:44: sweep.random.params.m[1]: hi above lo = 2, got 2"},
	{BASE "sweep: {random: {draws: 3, params: {h: [0, 1e7]}}}\n",
	 "t.yaml:3:44: sweep.random.params.h[1]: a number in [0, 1e+06] N s/m, got 1e7"},
	{BASE "sweep: {random: {draws: 3}}\n",
	 "t.yaml:3:17: sweep.random.params: required: {PARAM: [lo, hi], ...}"},
	{BASE "sweep: {grid: {m: 7}}\n",
	 "t.yaml:3:19: sweep.grid.m: a sequence of 1 to 10000 values, got 7"},
};

static void test_errors(void **state)
{
	(void)state;
	unsigned failed = 0;
	for (size_t i = 0; i < sizeof bad_files / sizeof bad_files[0]; i++) {
		free_cases();
		/* a refused file appends nothing, whatever was there before */
		assert_int_equal(case_file_parse("ok.yaml", BASE, strlen(BASE), &cases, &n_cases, err,
						 sizeof err),
				 0);
		assert_int_equal(n_cases, 1);
		err[0] = '\0';
		const struct bad *b = &bad_files[i];
		const int rc = case_file_parse("t.yaml", b->text, strlen(b->text), &cases, &n_cases,
					       err, sizeof err);
		if (rc != -1 || strcmp(err, b->msg) != 0) {
			print_error("bad_files[%zu]:\n%s\nrc %d, message\n  %s\nexpected\n  %s\n", i,
				    b->text, rc, err, b->msg);
			failed++;
		}
		assert_int_equal(n_cases, 1);
		assert_null(strchr(err, '\n'));
	}
	assert_int_equal(failed, 0);
}

/* Errors built by code: sizes, depth, a name a file cannot carry. */
static void test_errors_generated(void **state)
{
	(void)state;
	char *text = malloc(1 << 16);
	assert_non_null(text);

	/* 33 faults */
	size_t k = (size_t)sprintf(text, BASE "faults:\n");
	for (int i = 0; i < 33; i++)
		k += (size_t)sprintf(text + k, "  - {at: 1, kind: clear}\n");
	assert_int_equal(parse_as("t.yaml", text), -1);
	assert_string_equal(err, "t.yaml:36:5: faults: at most 32 faults (pamhild's queue of scheduled "
				 "faults), got 33");

	/* 101 x 100 grid cases */
	k = (size_t)sprintf(text, BASE "sweep: {grid: {m: [");
	for (int i = 0; i < 101; i++)
		k += (size_t)sprintf(text + k, "%s%d", i ? ", " : "", i);
	k += (size_t)sprintf(text + k, "], h: [");
	for (int i = 0; i < 100; i++)
		k += (size_t)sprintf(text + k, "%s%d", i ? ", " : "", i);
	sprintf(text + k, "]}}\n");
	assert_int_equal(parse_as("t.yaml", text), -1);
	assert_string_equal(err, "t.yaml:3:8: sweep: at most 10000 cases per file");

	/* nested too deep */
	k = (size_t)sprintf(text, BASE "x: ");
	for (int i = 0; i < 40; i++)
		text[k++] = '[';
	text[k] = '\0';
	assert_int_equal(parse_as("t.yaml", text), -1);
	assert_string_equal(err, "t.yaml:3:28: yaml: nested deeper than 24 levels");

	/* the file's stem is no name */
	assert_int_equal(parse_as("cases/my case.yaml", BASE), -1);
	assert_string_equal(err, "cases/my case.yaml:1:1: name: required: the file's stem 'my case' is "
				 "not a name of [A-Za-z0-9._-], 1 to 64 characters");

	/* a newline in the file name stays out of the message */
	assert_int_equal(parse_as("a\nb.yaml", "name: x\nsuite: s\nduration: 0\n"), -1);
	assert_string_equal(err, "a?b.yaml:3:11: duration: a number in (0, 3600] s, got 0");

	/* a case name too long for a report once the sweep appends to it */
	assert_int_equal(parse_as("t.yaml",
				  BASE "name: nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn\n"
				       "sweep: {grid: {max_contraction: [0.123456], alpha0: [12.3457],"
				       " gas_index: [1.23457], T_S: [123.457]}}\n"),
			 -1);
	assert_string_equal(err, "t.yaml:4:8: sweep: a case name longer than 127 characters: "
				 "nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn[max_contraction="
				 "0.123456,alpha0=12.3457,gas_index=1.23457,T_S=123.457]");

	/* a NUL byte */
	assert_int_equal(case_file_parse("t.yaml", "duration: 1\0\n", 13, &cases, &n_cases, err,
					 sizeof err),
			 -1);
	assert_string_equal(err, "t.yaml:1:12: yaml: a control character (0x00)");

	/* a file that is not there */
	assert_int_equal(case_file_load("/nonexistent/x.yaml", &cases, &n_cases, err, sizeof err), -1);
	assert_string_equal(err, "/nonexistent/x.yaml: cannot open: No such file or directory");
	free(text);
}

/* ---- sweeps ---- */

static void test_sweep_grid(void **state)
{
	(void)state;
	parse_ok("name: sw\nduration: 1\ncontroller: {command: c}\n"
		 "server: {plant: {h: 1000, K: 4}}\n"
		 "sweep:\n  grid: {m: [20, 30.5, 40], h: [800, 1200]}\n");
	static const char *const names[] = {"sw[m=20,h=800]",	 "sw[m=20,h=1200]",
					    "sw[m=30.5,h=800]", "sw[m=30.5,h=1200]",
					    "sw[m=40,h=800]",	 "sw[m=40,h=1200]"};
	static const char *const m[] = {"20", "20", "30.5", "30.5", "40", "40"};
	static const char *const h[] = {"800", "1200", "800", "1200", "800", "1200"};
	assert_int_equal(n_cases, 6);
	for (size_t i = 0; i < 6; i++) {
		const struct test_case *c = &cases[i];
		assert_string_equal(c->name, names[i]);
		assert_string_equal(c->suite, "t");
		assert_int_equal(c->n_plant, 3);
		assert_string_equal(c->plant[0].key, "h"); /* replaced where it was written */
		assert_string_equal(c->plant[0].value, h[i]);
		assert_kv(c->plant, c->n_plant, "K", "4");
		assert_string_equal(c->plant[2].key, "m"); /* appended */
		assert_string_equal(c->plant[2].value, m[i]);
		assert_int_equal(c->sweep.kind, SWEEP_NONE);
		assert_int_equal(c->sweep.n_axes, 2);
		assert_string_equal(c->sweep.axes[0].param, "m");
		assert_int_equal(c->sweep.axes[0].n, 1);
		assert_true(c->sweep.axes[1].values[0] == strtod(h[i], NULL));
	}
	/* deep copies: freeing one leaves the others whole */
	case_free(&cases[0]);
	assert_string_equal(cases[1].controller.command, "c");
}

/* The generator against its references: splitmix64 from 0 starts
 * 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4; xoshiro256** from {1, 2, 3, 4}
 * gives 11520, then 0. */
static void test_rng(void **state)
{
	(void)state;
	struct case_rng r;
	case_rng_seed(&r, 0);
	assert_true(r.s[0] == 0xe220a8397b1dcdafu && r.s[1] == 0x6e789e6aa1b965f4u);
	r = (struct case_rng){{1, 2, 3, 4}};
	assert_true(case_rng_uniform(&r) == (double)(11520 >> 11) * 0x1.0p-53);
	assert_true(case_rng_uniform(&r) == 0.0);
}

static const char random_file[] = "name: rnd\nseed: 7\nduration: 1\ncontroller: {command: c}\n"
				  "server: {plant: {m_M: 10}}\n"
				  "sweep:\n  random: {draws: 20, params: {m_M: [7, 13], h: [700, 1300]}}\n";

static void test_sweep_random(void **state)
{
	(void)state;
	parse_ok(random_file);
	assert_int_equal(n_cases, 20);
	double first[20][2];
	for (size_t i = 0; i < 20; i++) {
		const struct test_case *c = &cases[i];
		const double mm = c->sweep.axes[0].values[0], h = c->sweep.axes[1].values[0];
		assert_true(mm >= 7 && mm <= 13 && h >= 700 && h <= 1300);
		char name[128];
		snprintf(name, sizeof name, "rnd[m_M=%g,h=%g]", mm, h);
		assert_string_equal(c->name, name);
		/* the plant's text is the exact value */
		assert_true(strtod(kv(c->plant, c->n_plant, "m_M")->value, NULL) == mm);
		assert_true(strtod(kv(c->plant, c->n_plant, "h")->value, NULL) == h);
		assert_int_equal(c->n_plant, 2);
		first[i][0] = mm;
		first[i][1] = h;
	}
	/* the same numbers on every machine: pinned */
	assert_string_equal(cases[0].plant[0].value, "11.203458893078137");
	assert_string_equal(cases[0].plant[1].value, "867.2507376842706");
	assert_string_equal(cases[19].name, "rnd[m_M=12.5212,h=1289.96]");
	/* and in every load */
	parse_ok(random_file);
	for (size_t i = 0; i < 20; i++)
		assert_true(cases[i].sweep.axes[0].values[0] == first[i][0] &&
			    cases[i].sweep.axes[1].values[0] == first[i][1]);
	/* another seed, other draws */
	char other[sizeof random_file];
	strcpy(other, random_file);
	other[strstr(other, "seed: 7") - other + 6] = '8';
	parse_ok(other);
	assert_false(cases[0].sweep.axes[0].values[0] == first[0][0]);
}

/* ---- shards ---- */

static char joined[64][160];

static void test_shard(void **state)
{
	(void)state;
	static const char *const files[][2] = {
		{"a.yaml", "suite: a\nduration: 1\ncontroller: {command: c}\n"
			   "sweep: {grid: {m: [1, 2, 3], h: [4, 5]}}\n"},
		{"b.yaml", "suite: a-b\nname: x\nduration: 1\ncontroller: {command: c}\n"},
		{"c.yaml", "suite: a\nname: Z\nduration: 1\ncontroller: {command: c}\n"
			   "sweep: {random: {draws: 5, params: {m: [1, 2]}}}\n"},
		{"d.yaml", "suite: a.b\nname: z\nduration: 1\ncontroller: {command: c}\n"},
	};
	free_cases();
	for (size_t i = 0; i < 4; i++)
		assert_int_equal(case_file_parse(files[i][0], files[i][1], strlen(files[i][1]), &cases,
						 &n_cases, err, sizeof err),
				 0);
	assert_int_equal(n_cases, 13);
	for (size_t i = 0; i < n_cases; i++)
		snprintf(joined[i], sizeof joined[i], "%s/%s", cases[i].suite, cases[i].name);
	size_t idx[64];
	for (unsigned of = 1; of <= 3; of++) {
		unsigned seen[64] = {0};
		for (unsigned k = 1; k <= of; k++) {
			long m = case_shard(cases, n_cases, k, of, idx, err, sizeof err);
			assert_true(m >= 0);
			for (long j = 0; j < m; j++) {
				seen[idx[j]]++;
				if (j > 0)
					assert_true(strcmp(joined[idx[j - 1]], joined[idx[j]]) < 0);
			}
			/* the rank of each is k - 1 modulo N */
			for (long j = 0; j < m; j++) {
				size_t rank = 0;
				for (size_t i = 0; i < n_cases; i++)
					rank += strcmp(joined[i], joined[idx[j]]) < 0;
				assert_int_equal(rank % of, k - 1);
			}
		}
		for (size_t i = 0; i < n_cases; i++)
			assert_int_equal(seen[i], 1);
	}
	/* "a-b/x" < "a.b/z" < "a/..." by strcmp of the whole "SUITE/NAME" */
	assert_int_equal(case_shard(cases, n_cases, 1, 1, idx, err, sizeof err), 13);
	assert_string_equal(joined[idx[0]], "a-b/x");
	assert_string_equal(joined[idx[1]], "a.b/z");
	assert_string_equal(joined[idx[2]], "a/Z[m=1.39133]");

	assert_int_equal(case_shard(cases, n_cases, 0, 2, idx, err, sizeof err), -1);
	assert_string_equal(err, "--shard 0/2: K/N with 1 <= K <= N");
	assert_int_equal(case_shard(cases, n_cases, 3, 2, idx, err, sizeof err), -1);

	/* the same SUITE/NAME from two files */
	assert_int_equal(case_file_parse("e.yaml", files[1][1], strlen(files[1][1]), &cases, &n_cases,
					 err, sizeof err),
			 0);
	assert_int_equal(case_shard(cases, n_cases, 1, 2, idx, err, sizeof err), -1);
	assert_string_equal(err, "case a-b/x twice (in b.yaml and e.yaml): names must be unique");
}

/* ---- docs/testing.md's example, and the fixture copied from it ---- */

static char *read_all(const char *path)
{
	FILE *f = fopen(path, "rb");
	if (f == NULL)
		fail_msg("cannot open %s", path);
	char *buf = calloc(1, 1 << 20);
	assert_non_null(buf);
	size_t n = fread(buf, 1, (1 << 20) - 1, f);
	buf[n] = '\0';
	fclose(f);
	return buf;
}

static void test_doc_example(void **state)
{
	(void)state;
	char *doc = read_all(SOURCE_ROOT "/docs/testing.md");
	char *fixture = read_all(SOURCE_ROOT "/tests/unit/pamhil-test/cases/doc-example.yaml");
	char *start = strstr(strstr(doc, "## A case file"), "```yaml\n");
	assert_non_null(start);
	start += strlen("```yaml\n");
	char *end = strstr(start, "```\n");
	assert_non_null(end);
	*end = '\0';
	assert_string_equal(start, fixture); /* the fixture is the doc's block */

	free_cases();
	if (case_file_load(SOURCE_ROOT "/tests/unit/pamhil-test/cases/doc-example.yaml", &cases,
			   &n_cases, err, sizeof err) != 0)
		fail_msg("the doc's example: %s", err);
	assert_int_equal(n_cases, 6);
	assert_string_equal(cases[0].name, "pid-step-0.8[m=20,h=800]");
	assert_string_equal(cases[5].name, "pid-step-0.8[m=40,h=1200]");
	const struct test_case *c = &cases[0];
	assert_string_equal(c->suite, "pid");
	assert_true(c->seed == 7 && c->timeout_s == 120.0);
	assert_int_equal(c->reference.n, 4);
	assert_int_equal(c->n_faults, 3);
	assert_true(c->faults[2].value == 2000.0); /* 0.002 MPa */
	assert_int_equal(c->n_expect, 11);
	assert_string_equal(c->expect[10].name, "holds-high");
	assert_int_equal(c->expect[4].cause, pamhil_CAUSE_LOAD_SEPARATION);
	free(doc);
	free(fixture);
}

/* ---- every key of pamhild's schema is taken where it belongs ---- */

/* libpamconfig's listing, each key at its default: server.plant for [plant],
 * server.safety for [safety], server.config for the [server] keys the case
 * does not set itself (refused there); and pamhild --describe-config lists
 * the same keys */
static void test_schema_keys(void **state)
{
	(void)state;
	char text[512];
	struct pam_config_key k;
	unsigned checked = 0, own = 0;
	for (size_t i = 0; pam_config_key_at(i, &k) == 0; i++) {
		const char *where = !strcmp(k.section, "plant")    ? "plant"
				    : !strcmp(k.section, "safety") ? "safety"
				    : !strcmp(k.section, "server") ? "config"
								   : NULL;
		if (where == NULL)
			continue;
		/* a path's default is shown quoted (''): a name stands for it */
		const char *value = k.type == PAM_CONFIG_PATH ? "x.csv" : k.default_text;
		snprintf(text, sizeof text, BASE "server:\n  %s: {%s: \"%s\"}\n", where, k.key, value);
		free_cases();
		if (parse_as("t.yaml", text) == 0) {
			checked++;
			continue;
		}
		/* refused only as a key the case sets itself */
		if (strcmp(where, "config") != 0 || strstr(err, "set by the case itself") == NULL)
			fail_msg("%s.%s = %s refused: %s", where, k.key, value, err);
		own++;
	}
	assert_true(checked > 50);
	assert_int_equal(own, 8);
	/* the alias of gas_index */
	parse_ok(BASE "server:\n  plant: {n: 1.2}\n");

	const char *pamhild = getenv("PAMHILD");
	if (pamhild == NULL)
		skip();
	char cmd[600], line[512], sec[32], key[128];
	snprintf(cmd, sizeof cmd, "%s --describe-config", pamhild);
	FILE *p = popen(cmd, "r");
	assert_non_null(p);
	unsigned listed = 0;
	struct pam_config_key found;
	char msg[256];
	/* the first table: section key bounds default meaning */
	while (fgets(line, sizeof line, p) && line[0] != '\n')
		if (strncmp(line, "section", 7) != 0 && sscanf(line, "%31s %127s", sec, key) == 2) {
			if (pam_config_find(sec, key, &found, msg, sizeof msg) != 0)
				fail_msg("pamhild --describe-config lists %s.%s: %s", sec, key, msg);
			listed++;
		}
	pclose(p);
	assert_true(listed > 25);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_teardown(test_full, teardown),
		cmocka_unit_test_teardown(test_defaults, teardown),
		cmocka_unit_test_teardown(test_errors, teardown),
		cmocka_unit_test_teardown(test_errors_generated, teardown),
		cmocka_unit_test_teardown(test_sweep_grid, teardown),
		cmocka_unit_test(test_rng),
		cmocka_unit_test_teardown(test_sweep_random, teardown),
		cmocka_unit_test_teardown(test_shard, teardown),
		cmocka_unit_test_teardown(test_doc_example, teardown),
		cmocka_unit_test_teardown(test_schema_keys, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
