/* test_backends.c - every backend of pamhild (hil_backend.h: the core's sim
 * and lockstep, server/rig/'s rig) through the same test: the table is complete and is the one its mode chooses; its
 * hardware I/O is harmless without hardware; a period through it gives a
 * finite sample that is the model's (sim, lockstep) or the rig's measurement
 * (rig); the watchdog reads its clock (wall for sim and rig, plant periods
 * for lockstep); a plant reset is honoured as the table says; the faults it
 * allows are the table's; what the mode needs follows from what it is. No
 * threads, no DDS, no socket. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "backend_rig.h"
#include "backends.h"
#include "can_config.h"
#include "hil_core.h"
#include "rig_master.h"

static const int64_t MS = 1000000;
static const double PERIOD_S = 1e-3;

struct fixture {
	int mode;
	struct hil_core core;
	struct pam_can_config can;
	struct hil_period_out out;
};

static int setup(void **state, int mode)
{
	static struct fixture f;
	struct pam_params p;
	struct pam_error err;
	memset(&f, 0, sizeof f);
	f.mode = mode;
	pam_params_table5(&p);
	struct hil_core_config cc = {.period_s = PERIOD_S, .mode = mode, .safety_enabled = true,
				     .shutdown_valve_mode = PAM_VALVE_HOLD, .backends = pamhild_backends};
	hil_core_safety_defaults(&cc.safety, &p, cc.period_s);
	if (hil_core_init(&f.core, &cc, &p, &err) != PAM_OK)
		return -1;
	/* rig: a master that was never opened, as before its socket exists */
	pam_can_config_default(&f.can);
	if (mode == HIL_MODE_RIG) {
		char msg[200];
		struct pam_rig_master *m;
		if (pam_rig_master_create(&f.can, &m, msg, sizeof msg) != 0 ||
		    hil_rig_backend_attach(&f.core.backend, m, msg, sizeof msg) != 0)
			return -1;
		pam_rig_master_start(m, 0);
	}
	*state = &f;
	return 0;
}

static int setup_sim(void **state) { return setup(state, HIL_MODE_SIM); }
static int setup_lockstep(void **state) { return setup(state, HIL_MODE_LOCKSTEP); }
static int setup_rig(void **state) { return setup(state, HIL_MODE_RIG); }

static int teardown(void **state)
{
	struct fixture *f = *state;
	f->core.backend.ops->close(&f->core.backend);
	hil_core_fini(&f->core);
	return 0;
}

/* one period as the RT loop runs it: read, the period, write */
static void period(struct fixture *f, int64_t now_ns, const struct hil_valve_cmd *v,
		   const struct hil_rig_inputs *measured, bool plant_reset)
{
	struct hil_backend *b = &f->core.backend;
	struct hil_period_in in = {.now_ns = now_ns, .valve = v, .plant_reset = plant_reset};
	struct hil_backend_status st = {.frames_rejected = 99};
	b->ops->read(b, now_ns, &st);
	assert_int_equal(st.frames_rejected, 0); /* no hardware, no frame */
	if (measured != NULL)
		hil_rig_backend_feed(b, measured);
	assert_int_equal(hil_core_period(&f->core, &in, &f->out), PAM_OK);
	b->ops->write(b, hil_core_applied(&f->core), now_ns);
	const struct hil_sample *s = &f->out.sample;
	assert_true(isfinite(s->x_m) && isfinite(s->v_m_s) && isfinite(s->p_Pa) &&
		    isfinite(s->true_x_m) && isfinite(s->true_p_Pa));
}

static const char *mode_name(int mode)
{
	static const char *names[] = {"sim", "lockstep", "rig"};
	return names[mode];
}

static void test_table_is_complete_and_chosen_by_its_mode(void **state)
{
	struct fixture *f = *state;
	const struct hil_backend_ops *ops = f->core.backend.ops;
	assert_ptr_equal(ops, pamhild_backend_for_mode(f->mode));
	assert_int_equal(ops->mode, f->mode);
	assert_string_equal(ops->name, mode_name(f->mode));
	assert_non_null(ops->close);
	assert_non_null(ops->read);
	assert_non_null(ops->write);
	assert_non_null(ops->measure);
	assert_non_null(ops->measure_after_step);
	assert_non_null(ops->command_age_s);
	assert_non_null(ops->safety_inputs);
	assert_int_equal(ops->open == NULL, ops->open_phase == NULL);
	assert_int_equal(ops->steps_on_request, f->mode == HIL_MODE_LOCKSTEP);
	assert_null(pamhild_backend_for_mode(3));
	assert_null(pamhild_backend_for_mode(-1));
	/* the core alone knows the model's backends only */
	assert_int_equal(hil_backend_for_mode(f->mode, NULL) != NULL, f->mode != HIL_MODE_RIG);
}

static void test_unknown_mode_is_refused(void **state)
{
	(void)state;
	struct hil_core c;
	struct pam_params p;
	struct pam_error err;
	pam_params_table5(&p);
	struct hil_core_config cc = {.period_s = PERIOD_S, .mode = 7};
	hil_core_safety_defaults(&cc.safety, &p, cc.period_s);
	assert_int_equal(hil_core_init(&c, &cc, &p, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "mode = 7"));
}

/* rig: opening an interface that does not exist fails with its name */
static void test_open_names_what_fails(void **state)
{
	struct fixture *f = *state;
	const struct hil_backend_ops *ops = f->core.backend.ops;
	if (ops->open == NULL)
		return;
	struct hil_backend b = {.ops = ops};
	struct pam_can_config can;
	char msg[256] = "";
	pam_can_config_default(&can);
	snprintf(can.iface, sizeof can.iface, "%s", "nocan9");
	assert_int_equal(ops->open(&b, &can, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "nocan9"));
	ops->close(&b);
	assert_null(b.state);
	ops->close(&b); /* as after no open at all (a stop during start-up) */
}

static void test_sample_is_the_backends_measurement(void **state)
{
	struct fixture *f = *state;
	struct hil_valve_cmd v = {.seq = 1, .mode = PAM_VALVE_FILL};
	for (int k = 0; k < 200; k++)
		period(f, k * MS, &v, NULL, false);
	const struct hil_sample *s = &f->out.sample;
	assert_int_equal(s->period, 200); /* a sample's period: periods done */
	assert_true(s->true_p_Pa > 1.5e5); /* the model filled in every mode */
	assert_false(s->measured);         /* nothing measured yet */
	if (!f->core.backend.ops->measures_sensors) {
		assert_true(s->x_m == s->true_x_m && s->p_Pa == s->true_p_Pa);
		return;
	}
	/* the rig's sample is what the sample carries; the twin goes on beside it */
	struct hil_rig_inputs r = {.valid = true, .x_m = 0.010, .p_Pa = 3.0e5, .v_valid = true,
				   .v_m_s = 0.02, .t_sample_s = 0.2};
	period(f, 200 * MS, &v, &r, false);
	assert_true(s->measured);
	assert_true(s->x_m == 0.010 && s->p_Pa == 3.0e5 && s->v_m_s == 0.02);
	assert_true(s->residual_x_m == 0.010 - s->true_x_m);
}

/* the watchdog's clock: a frozen wall clock trips lockstep (plant periods
 * pass) and not the others; 200 ms of wall clock in one period trips them */
static void test_watchdog_reads_the_backends_clock(void **state)
{
	struct fixture *f = *state;
	struct hil_valve_cmd v = {.seq = 1, .mode = PAM_VALVE_HOLD};
	period(f, 0, &v, NULL, false);
	for (int k = 0; k < 150; k++)
		period(f, 0, NULL, NULL, false);
	if (f->mode == HIL_MODE_LOCKSTEP) {
		assert_int_equal(f->out.sample.safety_state, PAM_SAFETY_TRIPPED);
		assert_int_equal(f->out.sample.safety_cause, PAM_CAUSE_WATCHDOG);
		return;
	}
	assert_int_equal(f->out.sample.safety_state, PAM_SAFETY_NORMAL);
	period(f, 200 * MS, NULL, NULL, false);
	assert_int_equal(f->out.sample.safety_state, PAM_SAFETY_TRIPPED);
	assert_int_equal(f->out.sample.safety_cause, PAM_CAUSE_WATCHDOG);
}

static void test_plant_reset_as_the_table_says(void **state)
{
	struct fixture *f = *state;
	struct hil_valve_cmd v = {.seq = 1, .mode = PAM_VALVE_FILL};
	for (int k = 0; k < 300; k++)
		period(f, k * MS, &v, NULL, false);
	uint64_t before = f->out.sample.period;
	double p_before = f->out.sample.true_p_Pa;
	period(f, 300 * MS, NULL, NULL, true);
	if (f->core.backend.ops->plant_resettable) {
		assert_true(f->out.sample.true_p_Pa < p_before); /* back to the rest state, one step on */
		assert_int_equal(f->out.sample.period, before + 1); /* time goes on */
	} else {
		assert_true(f->out.sample.true_p_Pa >= p_before - 1.0); /* the twin keeps filling */
	}
}

static void test_faults_the_table_allows(void **state)
{
	struct fixture *f = *state;
	uint32_t allowed = f->core.backend.ops->faults_possible;
	/* a sensor fault and CLEAR are possible everywhere; a load change only
	 * where the machine is the model */
	assert_true(allowed & (1u << HIL_FAULT_SENSOR_BIAS));
	assert_true(allowed & (1u << HIL_FAULT_SENSOR_STUCK));
	assert_true(allowed & (1u << HIL_FAULT_CLEAR));
	bool model = f->mode != HIL_MODE_RIG;
	assert_int_equal(!!(allowed & (1u << HIL_FAULT_LOAD_SEPARATION)), model);
	assert_int_equal(!!(allowed & (1u << HIL_FAULT_LOAD_CHANGE)), model);
	assert_int_equal(f->core.backend.ops->plant_resettable, model);
}

/* a machine is measured, may be moved by whoever reaches DDS and (the rig)
 * hangs on a CAN bus; the model is none of these */
static void test_what_the_mode_needs(void **state)
{
	struct fixture *f = *state;
	const struct hil_backend_ops *ops = f->core.backend.ops;
	bool machine = f->mode == HIL_MODE_RIG;
	assert_int_equal(ops->measures_sensors, machine);
	assert_int_equal(ops->needs_security, machine);
	assert_int_equal(ops->has_can_bus, machine);
	assert_int_equal(ops->open != NULL, ops->has_can_bus);
}

#define FOR_EVERY_BACKEND(t)                                              \
	cmocka_unit_test_setup_teardown(t, setup_sim, teardown),          \
	cmocka_unit_test_setup_teardown(t, setup_lockstep, teardown),     \
	cmocka_unit_test_setup_teardown(t, setup_rig, teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		FOR_EVERY_BACKEND(test_table_is_complete_and_chosen_by_its_mode),
		FOR_EVERY_BACKEND(test_open_names_what_fails),
		FOR_EVERY_BACKEND(test_sample_is_the_backends_measurement),
		FOR_EVERY_BACKEND(test_watchdog_reads_the_backends_clock),
		FOR_EVERY_BACKEND(test_plant_reset_as_the_table_says),
		FOR_EVERY_BACKEND(test_faults_the_table_allows),
		FOR_EVERY_BACKEND(test_what_the_mode_needs),
		cmocka_unit_test(test_unknown_mode_is_refused),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
