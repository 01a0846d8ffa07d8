/* test_canframe.c - frame-level tests of the rig's CANopen codec: every
 * frame of docs/can.md encoded and decoded against its hand-written byte
 * vector (node 5, every other setting default), malformed frames rejected
 * with their reason and counted, and the socket-free master and node state
 * machines. Suite "canframe" (host, no CAN needed).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include <linux/can/error.h>

#include "alloc_count.h"
#include "can_config.h"
#include "canopen401.h"
#include "cantext.h"
#include "rig_master.h"
#include "rig_node.h"
#include "socketcan.h"

#define MS 1000000LL

static struct pam_co_map map5(void)
{
	struct pam_co_map m;
	pam_co_map_default(&m, 5);
	return m;
}

static struct canfd_frame fr(const char *text)
{
	struct canfd_frame f;
	assert_int_equal(cantext_parse(text, &f), 0);
	return f;
}

static void assert_frame(const struct canfd_frame *f, const char *expected)
{
	char buf[160];
	cantext_format(f, buf, sizeof buf);
	assert_string_equal(buf, expected);
}

/* ---- NMT, SYNC, heartbeat, EMCY ---- */

static void test_nmt(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct canfd_frame f;
	struct pam_co_msg msg;
	pam_co_encode_nmt(&f, PAM_CO_NMT_START, 5);
	assert_frame(&f, "000#0105");
	pam_co_encode_nmt(&f, PAM_CO_NMT_RESET_NODE, 5);
	assert_frame(&f, "000#8105");
	pam_co_encode_nmt(&f, PAM_CO_NMT_PREOP, 0);
	assert_frame(&f, "000#8000");
	f = fr("000#0205");
	assert_int_equal(pam_co_parse(&m, &f, &msg), 0);
	assert_int_equal(msg.kind, PAM_CO_KIND_NMT);
	assert_int_equal(msg.u.nmt.command, PAM_CO_NMT_STOP);
	assert_int_equal(msg.u.nmt.node, 5);
	f = fr("000#0305");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_VALUE);
	f = fr("000#01");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_LENGTH);
	f = fr("000#0180");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_VALUE); /* node 128 */
}

static void test_sync(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct canfd_frame f;
	struct pam_co_msg msg;
	pam_co_encode_sync(&f, 0);
	assert_frame(&f, "080#");
	assert_int_equal(f.len, 0);
	pam_co_encode_sync(&f, 7);
	assert_frame(&f, "080#07");
	f = fr("080#");
	assert_int_equal(pam_co_parse(&m, &f, &msg), 0);
	assert_int_equal(msg.kind, PAM_CO_KIND_SYNC);
	assert_int_equal(msg.u.sync_counter, 0);
	f = fr("080#F0");
	assert_int_equal(pam_co_parse(&m, &f, &msg), 0);
	assert_int_equal(msg.u.sync_counter, 240);
	f = fr("080#00");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_VALUE);
	f = fr("080#F1");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_VALUE);
	f = fr("080#0101");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_LENGTH);
}

static void test_heartbeat(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct canfd_frame f;
	struct pam_co_msg msg;
	const struct { uint8_t state; const char *text; } v[] = {
		{ PAM_CO_STATE_BOOTUP, "705#00" },
		{ PAM_CO_STATE_STOPPED, "705#04" },
		{ PAM_CO_STATE_OPERATIONAL, "705#05" },
		{ PAM_CO_STATE_PREOP, "705#7F" },
	};
	for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
		pam_co_encode_heartbeat(&m, &f, v[i].state);
		assert_frame(&f, v[i].text);
		f = fr(v[i].text);
		assert_int_equal(pam_co_parse(&m, &f, &msg), 0);
		assert_int_equal(msg.kind, PAM_CO_KIND_HEARTBEAT);
		assert_int_equal(msg.u.state, v[i].state);
	}
	f = fr("705#03");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_VALUE);
	f = fr("705#85"); /* node-guarding toggle bit: not a heartbeat */
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_VALUE);
	f = fr("705#0500");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_LENGTH);
	f = fr("705#");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_LENGTH);
	assert_string_equal(pam_co_state_name(PAM_CO_STATE_PREOP), "pre-operational");
}

static void test_emcy(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct canfd_frame f;
	struct pam_co_msg msg;
	struct pam_co_emcy e = { .code = 0x8210, .error_register = 0x11,
				 .vendor = { 3, 5, 0, 0, 0 } };
	pam_co_encode_emcy(&m, &f, &e);
	assert_frame(&f, "085#1082110305000000");
	f = fr("085#0000000000000000");
	assert_int_equal(pam_co_parse(&m, &f, &msg), 0);
	assert_int_equal(msg.kind, PAM_CO_KIND_EMCY);
	assert_int_equal(msg.u.emcy.code, 0);
	f = fr("085#00FF81AABBCCDDEE");
	assert_int_equal(pam_co_parse(&m, &f, &msg), 0);
	assert_int_equal(msg.u.emcy.code, 0xFF00);
	assert_int_equal(msg.u.emcy.error_register, 0x81);
	assert_int_equal(msg.u.emcy.vendor[4], 0xEE);
	f = fr("085#108211");
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_LENGTH);
}

/* ---- PDOs ---- */

static void test_rpdo1(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct canfd_frame f;
	const struct { int valve; bool damper; const char *text; } v[] = {
		{ PAM_CO_VALVE_EXHAUST, false, "205#02" },
		{ PAM_CO_VALVE_HOLD, false, "205#00" },
		{ PAM_CO_VALVE_FILL, false, "205#01" },
		{ PAM_CO_VALVE_PROPORTIONAL, false, "205#08" },
		{ PAM_CO_VALVE_FILL, true, "205#05" },
		{ PAM_CO_VALVE_HOLD, true, "205#04" },
	};
	for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
		struct pam_co_outputs o = { .valve = v[i].valve, .damper = v[i].damper };
		assert_int_equal(pam_co_encode_rpdo1(&m, &f, &o), 0);
		assert_frame(&f, v[i].text);
		struct pam_co_outputs d = { .valve = -1 };
		f = fr(v[i].text);
		assert_int_equal(pam_co_decode_rpdo1(&m, &f, &d), 0);
		assert_int_equal(d.valve, v[i].valve);
		assert_int_equal(d.damper, v[i].damper);
	}
	struct pam_co_outputs o = { .valve = 7 };
	f = fr("205#00");
	assert_int_equal(pam_co_encode_rpdo1(&m, &f, &o), -PAM_CO_REJECT_VALUE);
	assert_frame(&f, "205#00"); /* untouched */
	struct pam_co_outputs d = { .valve = PAM_CO_VALVE_HOLD };
	f = fr("205#03"); /* fill and exhaust together */
	assert_int_equal(pam_co_decode_rpdo1(&m, &f, &d), -PAM_CO_REJECT_VALUE);
	f = fr("205#09"); /* prop and fill */
	assert_int_equal(pam_co_decode_rpdo1(&m, &f, &d), -PAM_CO_REJECT_VALUE);
	assert_int_equal(d.valve, PAM_CO_VALVE_HOLD);
	f = fr("205#0100");
	assert_int_equal(pam_co_decode_rpdo1(&m, &f, &d), -PAM_CO_REJECT_LENGTH);
	f = fr("205#F1"); /* unmapped bits 4..7 are ignored */
	assert_int_equal(pam_co_decode_rpdo1(&m, &f, &d), 0);
	assert_int_equal(d.valve, PAM_CO_VALVE_FILL);
	/* a remapped, two-byte output group */
	m.do_bytes = 2;
	m.bit_fill = 8;
	m.bit_exhaust = 9;
	m.bit_damper = 15;
	m.bit_prop = -1;
	o = (struct pam_co_outputs){ .valve = PAM_CO_VALVE_EXHAUST, .damper = true };
	assert_int_equal(pam_co_encode_rpdo1(&m, &f, &o), 0);
	assert_frame(&f, "205#0082");
	o.valve = PAM_CO_VALVE_PROPORTIONAL; /* no prop bit mapped */
	assert_int_equal(pam_co_encode_rpdo1(&m, &f, &o), -PAM_CO_REJECT_VALUE);
}

static void test_rpdo2(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct canfd_frame f;
	const struct { double u; const char *text; } v[] = {
		{ 0.0, "305#803E" }, { 1.0, "305#007D" }, { -1.0, "305#0000" },
		{ 0.5, "305#C05D" }, { -0.25, "305#E02E" },
	};
	for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
		struct pam_co_outputs o = { .valve = PAM_CO_VALVE_PROPORTIONAL, .u = v[i].u };
		assert_int_equal(pam_co_encode_rpdo2(&m, &f, &o), 0);
		assert_frame(&f, v[i].text);
		struct pam_co_outputs d = { .u = 99 };
		f = fr(v[i].text);
		assert_int_equal(pam_co_decode_rpdo2(&m, &f, &d), 0);
		assert_true(fabs(d.u - v[i].u) < 1e-12);
	}
	struct pam_co_outputs o = { .u = 1.5 };
	assert_int_equal(pam_co_encode_rpdo2(&m, &f, &o), -PAM_CO_REJECT_RANGE);
	o.u = NAN;
	assert_int_equal(pam_co_encode_rpdo2(&m, &f, &o), -PAM_CO_REJECT_RANGE);
	o.u = -1.0000001;
	assert_int_equal(pam_co_encode_rpdo2(&m, &f, &o), -PAM_CO_REJECT_RANGE);
	struct pam_co_outputs d = { .u = 0.25 };
	f = fr("305#FF7F"); /* 32767 > prop_raw_max 32000 */
	assert_int_equal(pam_co_decode_rpdo2(&m, &f, &d), -PAM_CO_REJECT_RANGE);
	f = fr("305#FFFF"); /* -1 < prop_raw_min 0 */
	assert_int_equal(pam_co_decode_rpdo2(&m, &f, &d), -PAM_CO_REJECT_RANGE);
	f = fr("305#80");
	assert_int_equal(pam_co_decode_rpdo2(&m, &f, &d), -PAM_CO_REJECT_LENGTH);
	assert_true(d.u == 0.25);
}

static void test_tpdo1(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct canfd_frame f;
	struct pam_co_inputs in = { .lower_stop = true };
	pam_co_encode_tpdo1(&m, &f, &in);
	assert_frame(&f, "185#01");
	in = (struct pam_co_inputs){ .upper_stop = true, .damper = true };
	pam_co_encode_tpdo1(&m, &f, &in);
	assert_frame(&f, "185#06");
	struct pam_co_inputs d;
	memset(&d, 0, sizeof d);
	f = fr("185#05");
	assert_int_equal(pam_co_decode_tpdo1(&m, &f, &d), 0);
	assert_true(d.lower_stop && d.damper && !d.upper_stop);
	assert_int_equal(d.digital, 5);
	f = fr("185#");
	assert_int_equal(pam_co_decode_tpdo1(&m, &f, &d), -PAM_CO_REJECT_LENGTH);
	f = fr("185#R");
	assert_int_equal(pam_co_decode_tpdo1(&m, &f, &d), -PAM_CO_REJECT_FORMAT);
	f = fr("00000185#01");
	assert_int_equal(pam_co_decode_tpdo1(&m, &f, &d), -PAM_CO_REJECT_FORMAT);
}

static void test_tpdo2(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct canfd_frame f;
	struct pam_co_inputs in = { .pressure_Pa = 0.6e6, .position_m = 0.35 };
	assert_int_equal(pam_co_encode_tpdo2(&m, &f, &in), 0);
	assert_frame(&f, "285#004B606D");
	in = (struct pam_co_inputs){ .pressure_Pa = 0.25e6, .position_m = -0.01 };
	assert_int_equal(pam_co_encode_tpdo2(&m, &f, &in), 0);
	assert_frame(&f, "285#401FE0FC");
	in = (struct pam_co_inputs){ 0 };
	pam_co_encode_tpdo2(&m, &f, &in);
	assert_frame(&f, "285#00000000");
	/* a sensor saturates at its span's ends */
	in = (struct pam_co_inputs){ .pressure_Pa = 2e6, .position_m = -1.0 };
	assert_int_equal(pam_co_encode_tpdo2(&m, &f, &in), 2);
	assert_frame(&f, "285#007D0083");

	struct pam_co_inputs d;
	memset(&d, 0, sizeof d);
	f = fr("285#004B606D");
	assert_int_equal(pam_co_decode_tpdo2(&m, &f, &d), 0);
	assert_true(fabs(d.pressure_Pa - 0.6e6) < 1e-6);
	assert_true(fabs(d.position_m - 0.35) < 1e-12);
	assert_int_equal(d.raw[0], 19200);
	assert_int_equal(d.raw[1], 28000);
	f = fr("285#401FE0FC");
	assert_int_equal(pam_co_decode_tpdo2(&m, &f, &d), 0);
	assert_true(fabs(d.position_m + 0.01) < 1e-12);
	/* short, long, out of range */
	struct pam_co_inputs keep = d;
	f = fr("285#004B60");
	assert_int_equal(pam_co_decode_tpdo2(&m, &f, &d), -PAM_CO_REJECT_LENGTH);
	f = fr("285#004B606D00");
	assert_int_equal(pam_co_decode_tpdo2(&m, &f, &d), -PAM_CO_REJECT_LENGTH);
	f = fr("285#FF7F606D"); /* pressure raw 32767 > 32000 */
	assert_int_equal(pam_co_decode_tpdo2(&m, &f, &d), -PAM_CO_REJECT_RANGE);
	f = fr("285#FFFF0000"); /* pressure raw -1 < 0 */
	assert_int_equal(pam_co_decode_tpdo2(&m, &f, &d), -PAM_CO_REJECT_RANGE);
	f = fr("285#00000080"); /* position raw -32768 < -32000 */
	assert_int_equal(pam_co_decode_tpdo2(&m, &f, &d), -PAM_CO_REJECT_RANGE);
	assert_memory_equal(&d, &keep, sizeof d);
	/* another node's TPDO2 is not ours */
	f = fr("286#004B606D");
	assert_int_equal(pam_co_decode_tpdo2(&m, &f, &d), -PAM_CO_REJECT_UNKNOWN_ID);
	/* CAN FD frame of the right length decodes the same */
	f = fr("285##1004B606D");
	assert_int_equal(pam_co_decode_tpdo2(&m, &f, &d), 0);
	assert_true(fabs(d.position_m - 0.35) < 1e-12);
}

static void test_classify_unknown(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct canfd_frame f;
	struct pam_co_msg msg;
	const char *unknown[] = { "123#00", "186#01", "706#05", "7FF#", "601#4000100000000000" };
	for (size_t i = 0; i < sizeof unknown / sizeof unknown[0]; i++) {
		f = fr(unknown[i]);
		assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_UNKNOWN_ID);
	}
	assert_int_equal(pam_co_classify(&m, 0x185), PAM_CO_KIND_TPDO1);
	assert_int_equal(pam_co_classify(&m, 0x205), PAM_CO_KIND_RPDO1);
	assert_int_equal(pam_co_classify(&m, 0x285), PAM_CO_KIND_TPDO2);
	assert_int_equal(pam_co_classify(&m, 0x305), PAM_CO_KIND_RPDO2);
	assert_int_equal(pam_co_classify(&m, 0x085), PAM_CO_KIND_EMCY);
	assert_int_equal(pam_co_classify(&m, 0x705), PAM_CO_KIND_HEARTBEAT);
	f = fr("20000040#0000000000000000"); /* EFF; error frames are filtered before */
	f.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
	assert_int_equal(pam_co_parse(&m, &f, &msg), -PAM_CO_REJECT_FORMAT);
	assert_string_equal(pam_co_reject_name(-PAM_CO_REJECT_RANGE), "range");
}

static void test_scale(void **state)
{
	(void)state;
	struct pam_co_scale s = { 32000, -32000, 0.0, 1.0 }; /* a reversed sensor */
	int16_t raw;
	double si;
	assert_int_equal(pam_co_si_to_raw(&s, 0.25, &raw), 0);
	assert_int_equal(raw, 16000);
	assert_int_equal(pam_co_raw_to_si(&s, -32000, &si), 0);
	assert_true(fabs(si - 1.0) < 1e-15);
	assert_int_equal(pam_co_raw_to_si(&s, 32001, &si), -PAM_CO_REJECT_RANGE);
	assert_int_equal(pam_co_si_to_raw(&s, 1.0001, &raw), -PAM_CO_REJECT_RANGE);
	assert_int_equal(pam_co_si_to_raw(&s, INFINITY, &raw), -PAM_CO_REJECT_RANGE);
	assert_int_equal(pam_co_si_to_raw_saturate(&s, 7.0, &raw), 1);
	assert_int_equal(raw, -32000);
	assert_int_equal(pam_co_si_to_raw_saturate(&s, NAN, &raw), 1);
	char msg[200];
	struct pam_co_map m = map5();
	assert_int_equal(pam_co_map_check(&m, msg, sizeof msg), 0);
	m.pressure.raw_max = m.pressure.raw_min;
	assert_int_equal(pam_co_map_check(&m, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "pressure raw_min"));
}

/* ---- config keys ---- */

static void expect_set_error(struct pam_can_config *c, const char *key, const char *value,
			     const char *needle)
{
	char msg[256];
	struct pam_can_config before = *c;
	assert_int_equal(pam_can_config_set(c, key, value, msg, sizeof msg), -1);
	if (!strstr(msg, needle))
		fail_msg("%s = %s: message \"%s\" lacks \"%s\"", key, value, msg, needle);
	assert_memory_equal(c, &before, sizeof before);
}

static void test_config_keys(void **state)
{
	(void)state;
	struct pam_can_config c;
	char msg[256];
	pam_can_config_default(&c);
	assert_int_equal(pam_can_config_validate(&c, msg, sizeof msg), 0);
	expect_set_error(&c, "node", "5", "unknown key \"node\"");
	expect_set_error(&c, "node_id", "0", "node_id = 0: must be 1..127");
	expect_set_error(&c, "node_id", "128", "must be 1..127");
	expect_set_error(&c, "node_id", "5x", "not an integer");
	expect_set_error(&c, "node_id", "", "not an integer");
	expect_set_error(&c, "heartbeat_timeout_ms", "5", "must be 10..60000 ms");
	expect_set_error(&c, "fd", "maybe", "must be true or false");
	expect_set_error(&c, "pressure_unit", "psi", "one of Pa, kPa, MPa, bar");
	expect_set_error(&c, "position_quantity", "angle", "contraction, arm");
	expect_set_error(&c, "sync_counter", "1", "CiA 301 reserves 1");
	expect_set_error(&c, "sync_counter", "241", "must be 0..240");
	expect_set_error(&c, "pressure_raw_max", "40000", "must be -32768..32767");
	expect_set_error(&c, "p_atm", "nan", "not a number");
	expect_set_error(&c, "iface", "a b", "no blank");
	expect_set_error(&c, "iface", "averyveryverylongname", "1..15 characters");
	expect_set_error(&c, "bit_fill", "64", "must be 0..63");

	assert_int_equal(pam_can_config_set(&c, "node_id", "0x05", msg, sizeof msg), 0);
	assert_int_equal(c.node_id, 5);
	assert_int_equal(pam_can_config_set(&c, "node_id", "010", msg, sizeof msg), 0);
	assert_int_equal(c.node_id, 10); /* decimal, not octal */
	assert_int_equal(pam_can_config_set(&c, "iface", "vcan0", msg, sizeof msg), 0);
	assert_string_equal(c.iface, "vcan0");
	assert_int_equal(pam_can_config_set(&c, "fd", "on", msg, sizeof msg), 0);
	assert_true(c.fd);
	assert_int_equal(pam_can_config_set(&c, "rx_filter", "all", msg, sizeof msg), 0);
	assert_true(c.rx_all);

	/* cross-key checks */
	pam_can_config_default(&c);
	assert_int_equal(pam_can_config_set(&c, "heartbeat_timeout_ms", "100", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_validate(&c, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "heartbeat_timeout_ms = 100: must be > heartbeat_period_ms"));
	pam_can_config_default(&c);
	assert_int_equal(pam_can_config_set(&c, "bit_damper", "0", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_validate(&c, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "output bit 0 is mapped twice"));
	pam_can_config_default(&c);
	assert_int_equal(pam_can_config_set(&c, "bit_fill", "9", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_validate(&c, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "bit_fill = 9: must be 0..7"));
	pam_can_config_default(&c);
	assert_int_equal(pam_can_config_set(&c, "position_channel", "2", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_validate(&c, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "ai_channels - 1"));
	pam_can_config_default(&c);
	assert_int_equal(pam_can_config_set(&c, "position_channel", "0", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_validate(&c, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "must differ"));
	pam_can_config_default(&c);
	assert_int_equal(pam_can_config_set(&c, "pressure_value_max", "0", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_validate(&c, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "pressure value span"));
}

static void test_config_units(void **state)
{
	(void)state;
	struct pam_can_config c;
	struct pam_co_map m;
	char msg[256];
	pam_can_config_default(&c);
	/* a 0..10 bar absolute sensor and a 0..2000 mm arm position transducer */
	const char *kv[][2] = {
		{ "pressure_unit", "bar" }, { "pressure_reference", "absolute" },
		{ "pressure_value_min", "0" }, { "pressure_value_max", "10" },
		{ "pressure_raw_min", "0" }, { "pressure_raw_max", "10000" },
		{ "position_unit", "mm" }, { "position_quantity", "arm" },
		{ "position_value_min", "0" }, { "position_value_max", "2000" },
		{ "position_raw_min", "0" }, { "position_raw_max", "20000" },
		{ "lever_K", "4" },
	};
	for (size_t i = 0; i < sizeof kv / sizeof kv[0]; i++)
		assert_int_equal(pam_can_config_set(&c, kv[i][0], kv[i][1], msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_validate(&c, msg, sizeof msg), 0);
	pam_can_config_to_map(&c, &m);
	assert_true(m.pressure.si_max == 1e6);
	assert_true(fabs(m.position.si_max - 2.0) < 1e-15);
	assert_true(pam_can_pressure_to_abs_Pa(&c, 7e5) == 7e5);
	assert_true(fabs(pam_can_position_to_contraction_m(&c, 1.2) - 0.3) < 1e-15);
	/* the default gauge sensor adds p_atm */
	pam_can_config_default(&c);
	assert_true(pam_can_pressure_to_abs_Pa(&c, 6e5) == 7e5);
	assert_true(pam_can_pressure_from_abs_Pa(&c, 7e5) == 6e5);
}

static void test_config_describe_write(void **state)
{
	(void)state;
	struct pam_can_config c, r;
	char msg[256], *buf = NULL;
	size_t len = 0;
	pam_can_config_default(&c);
	pam_can_config_set(&c, "node_id", "9", msg, sizeof msg);
	pam_can_config_set(&c, "pressure_reference", "absolute", msg, sizeof msg);
	pam_can_config_set(&c, "velocity_filter_ms", "0.5", msg, sizeof msg);
	FILE *f = open_memstream(&buf, &len);
	pam_can_config_write(&c, f);
	fclose(f);
	/* read it back line by line */
	pam_can_config_default(&r);
	int lines = 0;
	for (char *line = strtok(buf, "\n"); line; line = strtok(NULL, "\n")) {
		char key[64], value[96];
		if (line[0] == '[')
			continue;
		assert_int_equal(sscanf(line, "%63s = %95s", key, value), 2);
		if (pam_can_config_set(&r, key, value, msg, sizeof msg))
			fail_msg("%s", msg);
		lines++;
	}
	free(buf);
	assert_true(lines >= 40);
	assert_memory_equal(&r, &c, sizeof c);
	buf = NULL;
	f = open_memstream(&buf, &len);
	pam_can_config_describe(f);
	fclose(f);
	assert_non_null(strstr(buf, "heartbeat_timeout_ms"));
	assert_non_null(strstr(buf, "pressure_reference"));
	assert_non_null(strstr(buf, "contraction|arm"));
	free(buf);
}

/* ---- error frames ---- */

static void test_error_frames(void **state)
{
	(void)state;
	struct canfd_frame f;
	struct pam_can_error_info e;
	memset(&f, 0, sizeof f);
	f.can_id = 0x185;
	assert_int_equal(pam_can_parse_error_frame(&f, &e), -1);
	f.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
	f.len = CAN_ERR_DLC;
	assert_int_equal(pam_can_parse_error_frame(&f, &e), 0);
	assert_true(e.bus_off && !e.restarted && !e.passive);
	f.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT;
	f.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
	f.data[6] = 136;
	f.data[7] = 3;
	assert_int_equal(pam_can_parse_error_frame(&f, &e), 0);
	assert_true(e.passive && !e.warning && e.have_counters);
	assert_int_equal(e.tec, 136);
	f.data[1] = CAN_ERR_CRTL_ACTIVE;
	pam_can_parse_error_frame(&f, &e);
	assert_true(e.active && !e.passive);
}

/* ---- the master without a socket ---- */

static struct pam_can_config cfg5(void)
{
	struct pam_can_config c;
	char msg[200];
	pam_can_config_default(&c);
	assert_int_equal(pam_can_config_set(&c, "node_id", "5", msg, sizeof msg), 0);
	return c;
}

static int tx_text(struct pam_rig_master *m, const struct pam_rig_command *cmd, int64_t t,
		   char out[PAM_RIG_TX_MAX][64], int *bad)
{
	struct canfd_frame f[PAM_RIG_TX_MAX];
	int n = pam_rig_master_build_tx(m, cmd, t, f, bad);
	for (int i = 0; i < n; i++)
		cantext_format(&f[i], out[i], 64);
	pam_rig_master_sync_sent(m, t);
	return n;
}

static void feed(struct pam_rig_master *m, const char *text, int64_t t)
{
	struct canfd_frame f = fr(text);
	pam_rig_master_handle_frame(m, &f, t);
}

static void test_master_nmt_and_tx(void **state)
{
	(void)state;
	struct pam_can_config c = cfg5();
	struct pam_rig_master *m;
	char msg[200], out[PAM_RIG_TX_MAX][64];
	int bad;
	assert_int_equal(pam_rig_master_create(&c, &m, msg, sizeof msg), 0);
	struct pam_rig_command hold = { .valve_mode = PAM_CO_VALVE_HOLD };
	pam_rig_master_start(m, 0);
	assert_int_equal(tx_text(m, &hold, 0, out, &bad), 4);
	assert_string_equal(out[0], "000#0105");
	assert_string_equal(out[1], "205#00");
	assert_string_equal(out[2], "305#803E");
	assert_string_equal(out[3], "080#");
	assert_int_equal(bad, 0);
	assert_int_equal(tx_text(m, &hold, 1 * MS, out, &bad), 3); /* no second start */
	/* pre-operational heartbeat: start again, but not more often than nmt_retry_ms */
	feed(m, "705#7F", 50 * MS);
	assert_int_equal(tx_text(m, &hold, 50 * MS, out, &bad), 3);
	assert_int_equal(tx_text(m, &hold, 200 * MS, out, &bad), 4);
	assert_string_equal(out[0], "000#0105");
	/* operational: nothing pending */
	feed(m, "705#05", 210 * MS);
	assert_int_equal(tx_text(m, &hold, 500 * MS, out, &bad), 3);
	/* boot-up (node rebooted): start at once */
	feed(m, "705#00", 501 * MS);
	assert_int_equal(tx_text(m, &hold, 502 * MS, out, &bad), 4);
	assert_string_equal(out[0], "000#0105");
	const struct pam_rig_status *st = pam_rig_master_status(m);
	assert_int_equal(st->c.nmt_starts, 3);
	assert_int_equal(st->c.bootups, 1);
	assert_int_equal(st->node_state, PAM_CO_STATE_BOOTUP);
	/* stopped on purpose: not restarted */
	feed(m, "705#04", 600 * MS);
	assert_int_equal(tx_text(m, &hold, 900 * MS, out, &bad), 3);
	/* commands */
	struct pam_rig_command cmd = { .valve_mode = PAM_CO_VALVE_FILL, .damper = true };
	tx_text(m, &cmd, 901 * MS, out, &bad);
	assert_string_equal(out[0], "205#05");
	cmd = (struct pam_rig_command){ .valve_mode = PAM_CO_VALVE_PROPORTIONAL, .valve_u = -0.25 };
	tx_text(m, &cmd, 902 * MS, out, &bad);
	assert_string_equal(out[0], "205#08");
	assert_string_equal(out[1], "305#E02E");
	/* bad commands: replaced by HOLD (damper kept), reason returned */
	cmd = (struct pam_rig_command){ .valve_mode = 9, .damper = true };
	tx_text(m, &cmd, 903 * MS, out, &bad);
	assert_int_equal(bad, -PAM_CO_REJECT_VALUE);
	assert_string_equal(out[0], "205#04");
	cmd = (struct pam_rig_command){ .valve_mode = PAM_CO_VALVE_PROPORTIONAL, .valve_u = NAN };
	tx_text(m, &cmd, 904 * MS, out, &bad);
	assert_int_equal(bad, -PAM_CO_REJECT_RANGE);
	assert_string_equal(out[0], "205#00");
	assert_string_equal(out[1], "305#803E");
	pam_rig_master_destroy(m);
}

static void test_master_sync_counter(void **state)
{
	(void)state;
	struct pam_can_config c = cfg5();
	struct pam_rig_master *m;
	char msg[200], out[PAM_RIG_TX_MAX][64];
	int bad;
	assert_int_equal(pam_can_config_set(&c, "sync_counter", "3", msg, sizeof msg), 0);
	assert_int_equal(pam_rig_master_create(&c, &m, msg, sizeof msg), 0);
	struct pam_rig_command hold = { .valve_mode = PAM_CO_VALVE_HOLD };
	const char *expect[] = { "080#01", "080#02", "080#03", "080#01", "080#02" };
	for (int i = 0; i < 5; i++) {
		int n = tx_text(m, &hold, i * MS, out, &bad);
		assert_string_equal(out[n - 1], expect[i]);
	}
	pam_rig_master_destroy(m);
}

static void test_master_measurement(void **state)
{
	(void)state;
	struct pam_can_config c = cfg5();
	struct pam_rig_master *m;
	char msg[200], out[PAM_RIG_TX_MAX][64];
	int bad;
	assert_int_equal(pam_can_config_set(&c, "velocity_filter_ms", "0", msg, sizeof msg), 0);
	assert_int_equal(pam_rig_master_create(&c, &m, msg, sizeof msg), 0);
	struct pam_rig_command hold = { .valve_mode = PAM_CO_VALVE_HOLD };
	pam_rig_master_start(m, 0);
	feed(m, "705#05", 0);
	tx_text(m, &hold, 1 * MS, out, &bad);
	feed(m, "185#01", 1 * MS + 200000);
	feed(m, "285#004B606D", 1 * MS + 300000);
	pam_rig_master_update(m, 2 * MS);
	const struct pam_rig_measurement *ms = pam_rig_master_measurement(m);
	const struct pam_rig_status *st = pam_rig_master_status(m);
	assert_true(ms->valid && ms->di_valid && ms->lower_stop && !ms->upper_stop);
	assert_true(fabs(ms->p_Pa - 7e5) < 1e-6); /* 0.6 MPa gauge + p_atm */
	assert_true(fabs(ms->x_m - 0.35) < 1e-12);
	assert_true(fabs(ms->arm_m - 1.75) < 1e-12);
	assert_int_equal(ms->sample_sync_ns, 1 * MS);
	assert_true(st->ready);
	/* next SYNC at 2 ms, position 0.35 + 0.0025 m (raw 28200): v = 2.5 m/s */
	tx_text(m, &hold, 2 * MS, out, &bad);
	feed(m, "285#004B286E", 2 * MS + 300000);
	pam_rig_master_update(m, 3 * MS);
	assert_true(fabs(ms->x_m - 0.3525) < 1e-12);
	assert_true(fabs(ms->v_m_s - 2.5) < 1e-9);
	assert_true(fabs(ms->arm_v_m_s - 12.5) < 1e-9);
	assert_int_equal(ms->samples, 2);
	/* rejects counted by reason; the measurement is kept */
	feed(m, "285#004B60", 3 * MS);
	feed(m, "285#FF7F606D", 3 * MS);
	feed(m, "123#00", 3 * MS);
	feed(m, "185#R", 3 * MS);
	feed(m, "080#", 3 * MS); /* another master's SYNC: counted, not rejected */
	assert_int_equal(st->c.rx_rejected[PAM_CO_REJECT_LENGTH], 1);
	assert_int_equal(st->c.rx_rejected[PAM_CO_REJECT_RANGE], 1);
	assert_int_equal(st->c.rx_rejected[PAM_CO_REJECT_UNKNOWN_ID], 1);
	assert_int_equal(st->c.rx_rejected[PAM_CO_REJECT_FORMAT], 1);
	assert_int_equal(st->c.rx_rejected_total, 4);
	assert_int_equal(st->c.rx_unexpected, 1);
	assert_true(fabs(ms->x_m - 0.3525) < 1e-12);
	/* EMCY */
	feed(m, "085#1082110305000000", 4 * MS);
	assert_true(st->emcy_active);
	assert_int_equal(st->emcy_code, 0x8210);
	feed(m, "085#0000000000000000", 5 * MS);
	assert_false(st->emcy_active);
	pam_rig_master_destroy(m);
}

/* a node that answers late: two TPDO2 drained in one rx call still get the
 * times of the SYNCs they answer (the oldest unanswered first) */
static void test_master_late_answers(void **state)
{
	(void)state;
	struct pam_can_config c = cfg5();
	struct pam_rig_master *m;
	char msg[200], out[PAM_RIG_TX_MAX][64];
	int bad;
	assert_int_equal(pam_can_config_set(&c, "velocity_filter_ms", "0", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_set(&c, "pdo_stale_syncs", "4", msg, sizeof msg), 0);
	assert_int_equal(pam_rig_master_create(&c, &m, msg, sizeof msg), 0);
	const struct pam_rig_measurement *ms = pam_rig_master_measurement(m);
	struct pam_rig_command hold = { .valve_mode = PAM_CO_VALVE_HOLD };
	pam_rig_master_start(m, 0);
	tx_text(m, &hold, 1 * MS, out, &bad);
	feed(m, "285#004B606D", 1 * MS + 100000); /* x = 0.35 for SYNC 1 */
	tx_text(m, &hold, 2 * MS, out, &bad);
	tx_text(m, &hold, 3 * MS, out, &bad);
	feed(m, "285#004B286E", 3 * MS + 100000); /* x = 0.3525 for SYNC 2 */
	assert_int_equal(ms->sample_sync_ns, 2 * MS);
	assert_true(fabs(ms->v_m_s - 2.5) < 1e-9);
	feed(m, "285#004BF06E", 3 * MS + 200000); /* x = 0.355 for SYNC 3 */
	assert_int_equal(ms->sample_sync_ns, 3 * MS);
	assert_true(fabs(ms->v_m_s - 2.5) < 1e-9);
	/* an answer lost: SYNCs 4..9 unanswered; only the last 4 are remembered */
	for (int k = 4; k <= 9; k++)
		tx_text(m, &hold, k * MS, out, &bad);
	feed(m, "285#004BF06E", 9 * MS + 100000);
	assert_int_equal(ms->sample_sync_ns, 6 * MS);
	/* a duplicate answer (no SYNC left): the newest SYNC's time, no velocity step */
	for (int i = 0; i < 3; i++)
		feed(m, "285#004BF06E", 9 * MS + 200000);
	feed(m, "285#004BF06E", 9 * MS + 300000);
	assert_int_equal(ms->sample_sync_ns, 9 * MS);
	assert_true(fabs(ms->v_m_s) < 1e-9);
	pam_rig_master_destroy(m);
}

/* velocity on a fixed time per SYNC: jitter of the SYNC send times is ignored */
static void test_master_velocity_period(void **state)
{
	(void)state;
	struct pam_can_config c = cfg5();
	struct pam_rig_master *m;
	char msg[200], out[PAM_RIG_TX_MAX][64];
	int bad;
	assert_int_equal(pam_can_config_set(&c, "velocity_filter_ms", "0", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_set(&c, "velocity_period_ms", "1", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_set(&c, "pdo_stale_syncs", "10", msg, sizeof msg), 0);
	assert_int_equal(pam_rig_master_create(&c, &m, msg, sizeof msg), 0);
	const struct pam_rig_measurement *ms = pam_rig_master_measurement(m);
	struct pam_rig_command hold = { .valve_mode = PAM_CO_VALVE_HOLD };
	pam_rig_master_start(m, 0);
	/* SYNCs 0.1 ms apart (a loop catching up): still 1 ms of plant time each */
	tx_text(m, &hold, 5 * MS, out, &bad);
	tx_text(m, &hold, 5 * MS + 100000, out, &bad);
	tx_text(m, &hold, 5 * MS + 200000, out, &bad);
	feed(m, "285#004B606D", 6 * MS); /* 0.35 */
	feed(m, "285#004B286E", 6 * MS); /* 0.3525 */
	assert_true(fabs(ms->v_m_s - 2.5) < 1e-9);
	feed(m, "285#004BF06E", 6 * MS); /* 0.355 */
	assert_true(fabs(ms->v_m_s - 2.5) < 1e-9);
	/* 5 mm in one SYNC period: 5 m/s */
	tx_text(m, &hold, 7 * MS, out, &bad);
	tx_text(m, &hold, 8 * MS, out, &bad);
	feed(m, "285#004B8070", 9 * MS); /* answers SYNC 4: 0.36 */
	assert_true(fabs(ms->v_m_s - 5.0) < 1e-9);
	feed(m, "285#004B8070", 9 * MS); /* SYNC 5: no motion */
	assert_true(fabs(ms->v_m_s) < 1e-9);
	pam_rig_master_destroy(m);
}

/* every sample, not only the newest: the ring keeps the last 64 */
static void test_master_sample_ring(void **state)
{
	(void)state;
	struct pam_can_config c = cfg5();
	struct pam_rig_master *m;
	char msg[200], out[PAM_RIG_TX_MAX][64];
	int bad;
	assert_int_equal(pam_can_config_set(&c, "pdo_stale_syncs", "200", msg, sizeof msg), 0);
	assert_int_equal(pam_rig_master_create(&c, &m, msg, sizeof msg), 0);
	struct pam_rig_command hold = { .valve_mode = PAM_CO_VALVE_HOLD };
	struct pam_rig_sample got[PAM_RIG_SAMPLE_RING];
	uint64_t cursor = 0;
	pam_rig_master_start(m, 0);
	for (int k = 1; k <= 3; k++)
		tx_text(m, &hold, k * MS, out, &bad);
	feed(m, "285#004B606D", 4 * MS);
	feed(m, "285#004B286E", 4 * MS);
	assert_int_equal(pam_rig_master_samples(m, &cursor, got, PAM_RIG_SAMPLE_RING), 2);
	assert_int_equal(cursor, 2);
	assert_int_equal(got[0].seq, 1);
	assert_int_equal(got[0].sync_ns, 1 * MS);
	assert_int_equal(got[1].sync_ns, 2 * MS);
	assert_true(fabs(got[1].x_m - 0.3525) < 1e-12);
	assert_true(fabs(got[1].p_Pa - 7e5) < 1e-6);
	assert_int_equal(pam_rig_master_samples(m, &cursor, got, PAM_RIG_SAMPLE_RING), 0);
	/* 100 more: only the newest 64 are left, in order */
	for (int k = 0; k < 100; k++) {
		tx_text(m, &hold, (10 + k) * MS, out, &bad);
		feed(m, "285#00000000", (10 + k) * MS + 1);
	}
	unsigned n = pam_rig_master_samples(m, &cursor, got, PAM_RIG_SAMPLE_RING);
	assert_int_equal(n, PAM_RIG_SAMPLE_RING);
	assert_int_equal(got[0].seq, 102 - PAM_RIG_SAMPLE_RING + 1);
	assert_int_equal(got[n - 1].seq, 102);
	assert_int_equal(cursor, 102);
	pam_rig_master_destroy(m);
}

static void test_master_flags(void **state)
{
	(void)state;
	struct pam_can_config c = cfg5();
	struct pam_rig_master *m;
	char msg[200], out[PAM_RIG_TX_MAX][64];
	int bad;
	assert_int_equal(pam_rig_master_create(&c, &m, msg, sizeof msg), 0);
	const struct pam_rig_status *st = pam_rig_master_status(m);
	struct pam_rig_command hold = { .valve_mode = PAM_CO_VALVE_HOLD };
	pam_rig_master_start(m, 1000 * MS);
	/* no heartbeat at all: lost once the timeout has passed since start */
	pam_rig_master_update(m, 1300 * MS);
	assert_false(st->heartbeat_lost);
	pam_rig_master_update(m, 1301 * MS);
	assert_true(st->heartbeat_lost);
	feed(m, "705#05", 1302 * MS);
	pam_rig_master_update(m, 1302 * MS);
	assert_false(st->heartbeat_lost);
	pam_rig_master_update(m, 1602 * MS);
	assert_false(st->heartbeat_lost);
	pam_rig_master_update(m, 1603 * MS);
	assert_true(st->heartbeat_lost);
	assert_int_equal(st->c.heartbeat_losses, 2);
	feed(m, "705#05", 1604 * MS);
	/* pdo_stale after pdo_stale_syncs (3) SYNCs without TPDO2 */
	for (int i = 0; i < 2; i++) {
		tx_text(m, &hold, (1605 + i) * MS, out, &bad);
		pam_rig_master_update(m, (1605 + i) * MS);
		assert_false(st->pdo_stale);
	}
	tx_text(m, &hold, 1608 * MS, out, &bad);
	pam_rig_master_update(m, 1608 * MS);
	assert_true(st->pdo_stale);
	assert_false(st->ready);
	feed(m, "285#00000000", 1608 * MS);
	pam_rig_master_update(m, 1608 * MS);
	assert_false(st->pdo_stale);
	assert_true(st->ready);
	/* error frames: warning, passive, active again; bus-off until restarted */
	struct canfd_frame e = { .can_id = CAN_ERR_FLAG | CAN_ERR_CRTL, .len = 8 };
	e.data[1] = CAN_ERR_CRTL_TX_WARNING;
	pam_rig_master_handle_frame(m, &e, 1609 * MS);
	pam_rig_master_update(m, 1609 * MS);
	assert_true(st->error_warning && !st->error_passive);
	assert_int_equal(st->error_state, PAM_CAN_ERROR_WARNING);
	e.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
	pam_rig_master_handle_frame(m, &e, 1609 * MS);
	pam_rig_master_update(m, 1609 * MS);
	assert_true(st->error_passive);
	assert_int_equal(st->error_state, PAM_CAN_ERROR_PASSIVE);
	e.data[1] = CAN_ERR_CRTL_TX_WARNING; /* back down to warning */
	pam_rig_master_handle_frame(m, &e, 1610 * MS);
	pam_rig_master_update(m, 1610 * MS);
	assert_true(st->error_warning && !st->error_passive);
	e.data[1] = CAN_ERR_CRTL_RX_OVERFLOW; /* no state change */
	pam_rig_master_handle_frame(m, &e, 1610 * MS);
	pam_rig_master_update(m, 1610 * MS);
	assert_true(st->error_warning && !st->error_passive);
	e.data[1] = CAN_ERR_CRTL_ACTIVE;
	pam_rig_master_handle_frame(m, &e, 1610 * MS);
	pam_rig_master_update(m, 1610 * MS);
	assert_false(st->error_passive || st->error_warning);
	e = (struct canfd_frame){ .can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF, .len = 8 };
	pam_rig_master_handle_frame(m, &e, 1611 * MS);
	pam_rig_master_update(m, 1611 * MS);
	assert_true(st->bus_off);
	assert_false(st->ready);
	assert_int_equal(st->error_state, PAM_CAN_BUS_OFF);
	e.can_id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
	pam_rig_master_handle_frame(m, &e, 1612 * MS);
	pam_rig_master_update(m, 1612 * MS);
	assert_false(st->bus_off);
	assert_int_equal(st->c.bus_offs, 1);
	assert_int_equal(st->c.error_frames, 7);
	/* link down counts as bus off */
	pam_rig_master_link(m, true);
	pam_rig_master_update(m, 1613 * MS);
	assert_true(st->bus_off && st->link_down);
	pam_rig_master_link(m, false);
	pam_rig_master_update(m, 1614 * MS);
	assert_false(st->bus_off);
	assert_int_equal(st->c.bus_offs, 2);
	pam_rig_master_destroy(m);
}

static void test_master_create_rejects_bad_config(void **state)
{
	(void)state;
	struct pam_can_config c = cfg5();
	struct pam_rig_master *m = NULL;
	char msg[200];
	c.bit_exhaust = c.bit_fill;
	assert_true(pam_rig_master_create(&c, &m, msg, sizeof msg) < 0);
	assert_null(m);
	assert_non_null(strstr(msg, "mapped twice"));
}

/* ---- the node ---- */

static void test_node(void **state)
{
	(void)state;
	struct pam_co_map m = map5();
	struct pam_rig_node n;
	struct canfd_frame f, t1, t2;
	pam_rig_node_init(&n, &m);
	f = fr("000#0105");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_IGNORED); /* not booted */
	pam_rig_node_boot(&n, &f);
	assert_frame(&f, "705#00");
	pam_rig_node_heartbeat(&n, &f);
	assert_frame(&f, "705#7F");
	f = fr("205#01");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_IGNORED); /* pre-op: no PDOs */
	f = fr("000#0106");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_IGNORED); /* another node */
	f = fr("000#0100"); /* broadcast start */
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_STATE);
	assert_true(pam_rig_node_operational(&n));
	pam_rig_node_heartbeat(&n, &f);
	assert_frame(&f, "705#05");
	/* RPDOs latch; they apply at the SYNC */
	f = fr("205#08");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_NONE);
	f = fr("305#C05D");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_NONE);
	assert_int_equal(n.applied.valve, PAM_CO_VALVE_HOLD);
	f = fr("080#");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_SYNC);
	const struct pam_co_outputs *o = pam_rig_node_apply(&n);
	assert_int_equal(o->valve, PAM_CO_VALVE_PROPORTIONAL);
	assert_true(fabs(o->u - 0.5) < 1e-12);
	/* TPDOs for the SYNC */
	struct pam_co_inputs in = { .lower_stop = true, .pressure_Pa = 0.6e6, .position_m = 0.35 };
	assert_int_equal(pam_rig_node_tpdos(&n, &in, &t1, &t2), 0);
	assert_frame(&t1, "185#01");
	assert_frame(&t2, "285#004B606D");
	/* a bad RPDO: rejected, counted, outputs kept, EMCY to report it */
	f = fr("205#03");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_REJECT);
	f = fr("205#0100");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_REJECT);
	struct pam_co_emcy e;
	pam_rig_node_reject_emcy(&n, &e);
	pam_co_encode_emcy(&m, &f, &e);
	assert_frame(&f, "085#1082110305000000");
	assert_int_equal(n.c.rejected[PAM_CO_REJECT_VALUE], 1);
	assert_int_equal(n.c.rejected[PAM_CO_REJECT_LENGTH], 1);
	assert_int_equal(n.received.valve, PAM_CO_VALVE_PROPORTIONAL);
	/* stop: SYNC ignored, outputs safe; reset: boot-up again */
	f = fr("000#0205");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_STATE);
	f = fr("080#");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_IGNORED);
	assert_int_equal(pam_rig_node_apply(&n)->valve, PAM_CO_VALVE_HOLD);
	f = fr("000#8205");
	assert_int_equal(pam_rig_node_handle(&n, &f), PAM_NODE_EV_RESET);
	pam_rig_node_boot(&n, &f);
	assert_frame(&f, "705#00");
	assert_int_equal(n.state, PAM_CO_STATE_PREOP);
}

/* master and node over an in-memory bus: start-up, commands reach the node's
 * outputs, the node's inputs reach the measurement; nothing allocates. */
static void test_master_node_loop_alloc_free(void **state)
{
	(void)state;
	struct pam_can_config c = cfg5();
	struct pam_co_map map;
	struct pam_rig_master *m;
	struct pam_rig_node n;
	char msg[200];
	pam_can_config_to_map(&c, &map);
	assert_int_equal(pam_rig_master_create(&c, &m, msg, sizeof msg), 0);
	pam_rig_node_init(&n, &map);
	assert_int_equal(alloc_count_selftest(), 0);

	struct canfd_frame bus[8], f;
	int nbus = 0;
	pam_rig_node_boot(&n, &bus[nbus++]);
	unsigned long before = alloc_count();
	double x = 0.0, x_top = -1.0;
	const struct pam_co_outputs *applied = NULL;
	for (int k = 0; k < 2000; k++) {
		int64_t t = (int64_t)k * MS;
		for (int i = 0; i < nbus; i++)
			pam_rig_master_handle_frame(m, &bus[i], t);
		nbus = 0;
		pam_rig_master_update(m, t);
		if (k == 1000) /* the answer to SYNC 999: the top of the toy lift */
			x_top = pam_rig_master_measurement(m)->x_m;
		struct pam_rig_command cmd = { .valve_mode = k < 1000 ? PAM_CO_VALVE_FILL
								      : PAM_CO_VALVE_EXHAUST };
		struct canfd_frame tx[PAM_RIG_TX_MAX];
		int bad, ntx = pam_rig_master_build_tx(m, &cmd, t, tx, &bad);
		pam_rig_master_sync_sent(m, t);
		for (int i = 0; i < ntx; i++) {
			if (pam_rig_node_handle(&n, &tx[i]) != PAM_NODE_EV_SYNC)
				continue;
			applied = pam_rig_node_apply(&n);
			x += applied->valve == PAM_CO_VALVE_FILL ? 1e-4 : -1e-4; /* a toy plant */
			x = x < 0 ? 0 : x;
			struct pam_co_inputs in = { .lower_stop = x == 0, .pressure_Pa = 3e5,
						    .position_m = x };
			if (pam_rig_node_operational(&n)) {
				pam_rig_node_tpdos(&n, &in, &bus[nbus], &bus[nbus + 1]);
				nbus += 2;
			}
		}
		if (k % 100 == 0) {
			pam_rig_node_heartbeat(&n, &f);
			bus[nbus++] = f;
		}
	}
	for (int i = 0; i < nbus; i++) /* the answers to the last SYNC */
		pam_rig_master_handle_frame(m, &bus[i], 2000 * MS);
	pam_rig_master_update(m, 2000 * MS);
	unsigned long used = alloc_count() - before;
	const struct pam_rig_status *st = pam_rig_master_status(m);
	const struct pam_rig_measurement *ms = pam_rig_master_measurement(m);
	assert_int_equal(used, 0);
	assert_true(st->ready);
	assert_int_equal(st->c.nmt_starts, 1);
	assert_int_equal(st->c.rx_rejected_total, 0);
	assert_int_equal(n.c.rejected_total, 0);
	assert_non_null(applied);
	assert_int_equal(applied->valve, PAM_CO_VALVE_EXHAUST);
	/* filled for 1000 SYNCs (0.1 m), exhausted back to 0; 1 LSB = 12.5 um */
	assert_true(fabs(x_top - 0.1) < 1.3e-5);
	assert_true(fabs(ms->x_m - x) < 1.3e-5);
	assert_true(ms->samples > 1900);
	pam_rig_master_destroy(m);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_nmt),
		cmocka_unit_test(test_sync),
		cmocka_unit_test(test_heartbeat),
		cmocka_unit_test(test_emcy),
		cmocka_unit_test(test_rpdo1),
		cmocka_unit_test(test_rpdo2),
		cmocka_unit_test(test_tpdo1),
		cmocka_unit_test(test_tpdo2),
		cmocka_unit_test(test_classify_unknown),
		cmocka_unit_test(test_scale),
		cmocka_unit_test(test_config_keys),
		cmocka_unit_test(test_config_units),
		cmocka_unit_test(test_config_describe_write),
		cmocka_unit_test(test_error_frames),
		cmocka_unit_test(test_master_nmt_and_tx),
		cmocka_unit_test(test_master_sync_counter),
		cmocka_unit_test(test_master_measurement),
		cmocka_unit_test(test_master_late_answers),
		cmocka_unit_test(test_master_velocity_period),
		cmocka_unit_test(test_master_sample_ring),
		cmocka_unit_test(test_master_flags),
		cmocka_unit_test(test_master_create_rejects_bad_config),
		cmocka_unit_test(test_node),
		cmocka_unit_test(test_master_node_loop_alloc_free),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
