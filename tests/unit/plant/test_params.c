/* test_params.c - parameter names, bounds and messages: each bad value is
 * rejected with one message naming the parameter and its bound, and leaves
 * the parameters unchanged; presets and the readings by name. */
#include "plant_test_util.h"

static void expect_rejected(const char *name, const char *value, const char *needle)
{
	struct pam_params p, before;
	struct pam_error err = {0};
	pam_params_table5(&p);
	before = p;
	const int rc = pam_params_set(&p, name, value, &err);
	print_message("  %s=%s -> %s\n", name, value, err.msg);
	assert_true(rc == PAM_ERR_PARAM || rc == PAM_ERR_NOTFOUND);
	assert_non_null(strstr(err.msg, needle));
	assert_true(memcmp(&p, &before, sizeof p) == 0);
}

static void test_set_bounds(void **state)
{
	(void)state;
	expect_rejected("m", "-1", "m = -1 kg: must be in [0, 10000] kg");
	expect_rejected("m_M", "-0.5", "m_M = -0.5 kg");
	expect_rejected("alpha0", "0", "alpha0 = 0 deg: must be in (0, 54.7) deg");
	expect_rejected("alpha0", "54.7", "(0, 54.7) deg");
	expect_rejected("alpha0", "60", "alpha0 = 60 deg");
	expect_rejected("L0", "0", "L0 = 0 m: must be in (0, 100] m");
	expect_rejected("L0", "-1", "L0 = -1 m");
	expect_rejected("p_S", "0", "p_S = 0 MPa gauge: must be in (0, 10] MPa gauge");
	expect_rejected("p_S", "-0.2", "p_S");
	expect_rejected("K", "nan", "K = nan");
	expect_rejected("h", "inf", "h = inf");
	expect_rejected("D0", "abc", "D0 = 'abc': not a number");
	expect_rejected("gas_index", "0.9", "gas_index = 0.9");
	expect_rejected("n", "2", "gas_index = 2");
	expect_rejected("max_contraction", "0.5", "max_contraction");
	expect_rejected("zeta", "0", "zeta = 0");
	expect_rejected("T_S", "-3", "T_S = -3 K");
	expect_rejected("d", "0", "d = 0 m");
	expect_rejected("inertia", "heavy", "inertia = 'heavy': must be one of paper, printed, lever");
	expect_rejected("damper_velocity", "rod", "must be one of muscle, arm");
	expect_rejected("muscle", "DMSP-99", "muscle 'DMSP-99': unknown");
	expect_rejected("nonsense", "1", "unknown parameter 'nonsense'");
	/* a p_A above the supply makes p_S invalid: named with its bound */
	expect_rejected("p_A", "0.8", "above p_A = 0.8 MPa abs");
}

static void test_set_values(void **state)
{
	struct pam_params p;
	struct pam_error err = {0};
	(void)state;
	pam_params_table5(&p);
	assert_int_equal(pam_params_set(&p, "m", "20", &err), PAM_OK);
	assert_true(p.manip.load_kg == 20.0);
	assert_int_equal(pam_params_set(&p, "alpha0", "30", &err), PAM_OK);
	assert_true(fabs(p.muscle.alpha0_rad - 30.0 * M_PI / 180.0) < 1e-15);
	assert_string_equal(p.muscle.name, "custom");
	assert_int_equal(pam_params_set(&p, "p_S", "0.6", &err), PAM_OK); /* gauge */
	assert_true(fabs(p.pneu.p_supply_Pa - 0.7e6) < 1e-6);
	assert_int_equal(pam_params_set(&p, "inertia", "lever", &err), PAM_OK);
	assert_int_equal(p.manip.inertia, PAM_INERTIA_LEVER);
	assert_int_equal(pam_params_set(&p, "damper_velocity", "arm", &err), PAM_OK);
	assert_int_equal(p.manip.damper_velocity, PAM_DAMPER_ON_ARM);
	assert_int_equal(pam_params_set(&p, "n", "1.4", &err), PAM_OK);
	assert_true(p.pneu.gas_index == 1.4);
	assert_int_equal(pam_params_set(&p, "L0", "0.3", &err), PAM_OK);
	assert_int_equal(pam_params_set(&p, "muscle", "DMSP-20", &err), PAM_OK);
	assert_string_equal(p.muscle.name, "DMSP-20");
	assert_true(p.muscle.L0_m == 0.3); /* the preset keeps L0 */
	assert_true(p.muscle.D0_m == 0.020 && p.muscle.r_m == 6.1e-3 &&
		    p.muscle.q_N_per_m == 1.8e3);
	assert_true(fabs(p.muscle.alpha0_rad - 25.0 * M_PI / 180.0) < 1e-15);
}

static void test_validate_struct(void **state)
{
	struct pam_params p;
	struct pam_error err = {0};
	(void)state;
	pam_params_table5(&p);
	assert_int_equal(pam_params_validate(&p, &err), PAM_OK);
	p.manip.moving_kg = -1.0;
	assert_int_equal(pam_params_validate(&p, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "m_M = -1 kg"));
	pam_params_table5(&p);
	p.pneu.p_supply_Pa = 0.05e6;
	assert_int_equal(pam_params_validate(&p, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "p_S"));
	pam_params_table5(&p);
	p.muscle.alpha0_rad = NAN;
	assert_int_equal(pam_params_validate(&p, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "alpha0"));
	pam_params_table5(&p);
	p.manip.load_kg = 0.0, p.manip.moving_kg = 0.0;
	assert_int_equal(pam_params_validate(&p, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "moving mass must be > 0"));
	pam_params_table5(&p);
	p.manip.inertia = (enum pam_inertia_reading)9;
	assert_int_equal(pam_params_validate(&p, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "inertia"));
	struct pam_muscle mu;
	assert_int_equal(pam_muscle_preset("DMSP-40", -1.0, &mu, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "L0"));
	assert_int_equal(pam_muscle_preset("DMSP-50", 1.0, &mu, &err), PAM_ERR_NOTFOUND);
}

static void test_describe(void **state)
{
	char *buf = NULL;
	size_t len = 0;
	(void)state;
	FILE *f = open_memstream(&buf, &len);
	assert_non_null(f);
	pam_params_describe(f);
	fclose(f);
	static const char *const names[] = {"m ", "m_M", "K ", "h ", "k1", "g ", "L0", "D0",
					    "alpha0", "r ", "q ", "max_contraction", "p_S",
					    "p_A", "d ", "zeta", "R ", "T_S", "gas_index (n)",
					    "inertia", "damper_velocity", "muscle"};
	for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
		if (strstr(buf, names[i]) == NULL)
			fail_msg("describe lacks '%s'", names[i]);
	assert_non_null(strstr(buf, "(0, 54.7) deg"));
	free(buf);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_set_bounds),
		cmocka_unit_test(test_set_values),
		cmocka_unit_test(test_validate_struct),
		cmocka_unit_test(test_describe),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
