/* test_step_gate.c - lockstep's step gate in the comms thread (comms.h):
 * a StepRequest waits until the commands it names are in their rings, is
 * refused with the refused command's cause if one of them was refused, and
 * with REJECT_LOCKSTEP once it has waited more than COMMS_STEP_WAIT_NS (2 s)
 * on a fake clock; at most COMMS_PENDING_STEPS wait at once. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "comms.h"

#define T0 (INT64_C(1000) * 1000000000)

static struct step_gate g;
static struct validate_result res;

static int setup(void **state)
{
	(void)state;
	memset(&g, 0, sizeof g);
	memset(&res, 0x5a, sizeof res);
	return 0;
}

static pamhil_StepRequest request(uint64_t seq, uint64_t valve_seq, uint64_t operator_seq)
{
	return (pamhil_StepRequest){.rig_id = 1, .seq = seq, .periods = 1, .valve_seq = valve_seq,
				    .operator_seq = operator_seq};
}

static enum step_verdict verdict(unsigned i, int64_t now, int *cause)
{
	*cause = 12345;
	return step_gate_verdict(&g, &g.pending[i], now, cause, &res);
}

static void test_goes_when_commands_are_in(void **state)
{
	(void)state;
	pamhil_StepRequest q = request(1, 0, 0); /* names no command: goes at once */
	assert_true(step_gate_hold(&g, &q, T0, &res));
	int cause;
	assert_int_equal(verdict(0, T0, &cause), STEP_GO);

	q = request(2, 5, 3);
	assert_true(step_gate_hold(&g, &q, T0, &res));
	assert_int_equal(g.n_pending, 2);
	assert_int_equal(g.pending[1].since_ns, T0);
	assert_int_equal(verdict(1, T0, &cause), STEP_WAIT);
	g.valve.pushed = 5;
	assert_int_equal(verdict(1, T0 + 1, &cause), STEP_WAIT); /* the operator's 3 still missing */
	g.op.pushed = 4;                                          /* a newer one counts too */
	assert_int_equal(verdict(1, T0 + 2, &cause), STEP_GO);
	assert_int_equal(cause, 12345); /* untouched unless refused */
}

static void test_refused_after_2_s(void **state)
{
	(void)state;
	pamhil_StepRequest q = request(7, 5, 2);
	assert_true(step_gate_hold(&g, &q, T0, &res));
	int cause;
	assert_int_equal(verdict(0, T0 + COMMS_STEP_WAIT_NS, &cause), STEP_WAIT); /* 2 s: still */
	assert_int_equal(verdict(0, T0 + COMMS_STEP_WAIT_NS + 1, &cause), STEP_REFUSED);
	assert_int_equal(cause, pamhil_REJECT_LOCKSTEP);
	assert_int_equal(res.cause, pamhil_REJECT_LOCKSTEP);
	assert_string_equal(res.msg, "StepRequest 7: ValveCommand seq 5 / OperatorInput seq 2 not here after 2 s: "
				     "not stepped");
	/* the commands came in time after all: it goes, however late it is asked */
	g.valve.pushed = 5;
	g.op.pushed = 2;
	assert_int_equal(verdict(0, T0 + 10 * COMMS_STEP_WAIT_NS, &cause), STEP_GO);
}

static void test_refused_command(void **state)
{
	(void)state;
	pamhil_StepRequest q = request(3, 8, 4);
	assert_true(step_gate_hold(&g, &q, T0, &res));
	int cause;
	/* another seq refused: not this request's business */
	g.valve.refused = 7;
	g.valve.refused_cause = pamhil_REJECT_U_RANGE;
	assert_int_equal(verdict(0, T0, &cause), STEP_WAIT);
	/* the one it names: refused at once, with that command's cause in its reply */
	g.valve.refused = 8;
	g.valve.refused_cause = pamhil_REJECT_STALE;
	assert_int_equal(verdict(0, T0, &cause), STEP_REFUSED);
	assert_int_equal(cause, pamhil_REJECT_STALE);
	assert_int_equal(res.cause, pamhil_REJECT_LOCKSTEP);
	assert_string_equal(res.msg, "StepRequest 3: its ValveCommand seq 8 was refused (stale): not stepped");

	g.valve.refused = 0;
	g.valve.pushed = 8;
	g.op.refused = 4;
	g.op.refused_cause = pamhil_REJECT_MAILBOX_FULL;
	assert_int_equal(verdict(0, T0, &cause), STEP_REFUSED);
	assert_int_equal(cause, pamhil_REJECT_MAILBOX_FULL);
	assert_string_equal(res.msg, "StepRequest 3: its OperatorInput seq 4 was refused (mailbox_full): not stepped");

	/* a newer command pushed after the refused one covers the seq it names */
	g.op.pushed = 5;
	assert_int_equal(verdict(0, T0, &cause), STEP_GO);
}

static void test_full(void **state)
{
	(void)state;
	pamhil_StepRequest q;
	for (unsigned i = 0; i < COMMS_PENDING_STEPS; i++) {
		q = request(i + 1, 100, 0);
		assert_true(step_gate_hold(&g, &q, T0 + i, &res));
	}
	q = request(COMMS_PENDING_STEPS + 1, 100, 0);
	assert_false(step_gate_hold(&g, &q, T0, &res));
	assert_int_equal(res.cause, pamhil_REJECT_MAILBOX_FULL);
	assert_string_equal(res.msg, "StepRequest 65: 64 requests already wait for their commands");
	assert_int_equal(g.n_pending, COMMS_PENDING_STEPS);
	assert_int_equal(g.pending[COMMS_PENDING_STEPS - 1].req.seq, COMMS_PENDING_STEPS);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_goes_when_commands_are_in, setup),
		cmocka_unit_test_setup(test_refused_after_2_s, setup),
		cmocka_unit_test_setup(test_refused_command, setup),
		cmocka_unit_test_setup(test_full, setup),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
