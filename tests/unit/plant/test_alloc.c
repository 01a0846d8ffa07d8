/* test_alloc.c - pam_plant_step() allocates nothing after pam_plant_create():
 * malloc, calloc, realloc, free, posix_memalign, aligned_alloc and memalign
 * are interposed here (the executable's definitions win over libc's for
 * every library, SUNDIALS included) and counted around thousands of steps
 * that cover fill, hold, exhaust, proportional both ways, lift-off, landing,
 * the upper stop, damper on/off, load changes, operator force, the leak, a
 * rejected input, outputs and the headline figures. Plain assert-style test
 * without cmocka, so that no test framework allocates inside the window. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pam_headline.h"
#include "pam_plant.h"

extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t size);
extern void *__libc_realloc(void *p, size_t n);
extern void __libc_free(void *p);
extern void *__libc_memalign(size_t align, size_t n);

static volatile int counting;
static volatile long allocations, frees;

void *malloc(size_t n)
{
	if (counting)
		allocations++;
	return __libc_malloc(n);
}

void *calloc(size_t n, size_t size)
{
	if (counting)
		allocations++;
	return __libc_calloc(n, size);
}

void *realloc(void *p, size_t n)
{
	if (counting)
		allocations++;
	return __libc_realloc(p, n);
}

void free(void *p)
{
	if (counting && p)
		frees++;
	__libc_free(p);
}

int posix_memalign(void **out, size_t align, size_t n)
{
	if (counting)
		allocations++;
	void *p = __libc_memalign(align, n);
	if (p == NULL)
		return ENOMEM;
	*out = p;
	return 0;
}

void *aligned_alloc(size_t align, size_t n)
{
	if (counting)
		allocations++;
	return __libc_memalign(align, n);
}

void *memalign(size_t align, size_t n)
{
	if (counting)
		allocations++;
	return __libc_memalign(align, n);
}

#define CHECK(cond)                                                                       \
	do {                                                                              \
		if (!(cond)) {                                                            \
			fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
			exit(1);                                                          \
		}                                                                         \
	} while (0)

static struct pam_headline hl;

int main(void)
{
	struct pam_params p;
	struct pam_plant *pl = NULL;
	struct pam_error err = {0};
	struct pam_inputs in;
	struct pam_outputs o;
	struct pam_plant_stats st;
	bool saw_upper = false, saw_lower_again = false;

	/* the sanity of the counter itself */
	counting = 1;
	void *probe = malloc(16);
	counting = 0;
	free(probe);
	CHECK(allocations == 1);
	allocations = 0;

	pam_params_table5(&p);
	CHECK(pam_plant_create(&p, NULL, &pl, &err) == PAM_OK);
	pam_inputs_default(&p, &in);
	pam_headline_init(&hl, NULL);

	counting = 1;
	const struct pam_state *s = pam_plant_state(pl);
	for (int k = 0; k < 12000; k++) {
		const double t = k * 1e-3;
		in.valve = PAM_VALVE_FILL;
		in.valve_u = 0.0;
		in.load_kg = 30.0;
		in.damper_engaged = false;
		in.operator_force_N = 0.0;
		in.leak_area_m2 = 0.0;
		if (t >= 2.0 && t < 3.0) {
			in.load_kg = 0.0; /* separation: to the upper stop */
			in.damper_engaged = (k / 50) % 2;
		} else if (t >= 3.0 && t < 4.5) {
			in.valve = PAM_VALVE_EXHAUST; /* down and land */
		} else if (t >= 4.5 && t < 6.0) {
			in.valve = PAM_VALVE_PROPORTIONAL;
			in.valve_u = 0.8;
			in.operator_force_N = 20.0;
		} else if (t >= 6.0 && t < 7.0) {
			in.valve = PAM_VALVE_HOLD;
			in.load_kg = (k / 100) % 2 ? 20.0 : 30.0;
			in.leak_area_m2 = 2e-6;
		} else if (t >= 7.0 && t < 9.0) {
			in.valve = PAM_VALVE_PROPORTIONAL;
			in.valve_u = -0.6;
		} else if (t >= 9.0 && t < 10.0) {
			in.valve = (k / 7) % 2 ? PAM_VALVE_FILL : PAM_VALVE_HOLD;
		} else if (t >= 10.0) {
			in.valve = PAM_VALVE_EXHAUST;
			in.damper_engaged = true;
		}
		if (k == 3500) {
			struct pam_inputs bad = in;
			bad.valve_u = NAN;
			CHECK(pam_plant_step(pl, &bad, 1e-3, &err) == PAM_ERR_INPUT);
		}
		CHECK(pam_plant_step(pl, &in, 1e-3, &err) == PAM_OK);
		pam_plant_outputs(pl, &o);
		pam_headline_sample(&hl, o.t_s, o.arm_position_m, o.arm_velocity_m_s);
		saw_upper |= s->contact == PAM_CONTACT_UPPER;
		saw_lower_again |= t > 3.0 && s->contact == PAM_CONTACT_LOWER;
	}
	/* other period lengths too (10 kHz and 100 Hz) */
	for (int k = 0; k < 2000; k++)
		CHECK(pam_plant_step(pl, &in, 1e-4, &err) == PAM_OK);
	in.valve = PAM_VALVE_FILL;
	for (int k = 0; k < 100; k++)
		CHECK(pam_plant_step(pl, &in, 1e-2, &err) == PAM_OK);
	CHECK(pam_plant_reset(pl, NULL, &err) == PAM_OK);
	for (int k = 0; k < 500; k++)
		CHECK(pam_plant_step(pl, &in, 1e-3, &err) == PAM_OK);
	counting = 0;

	pam_plant_get_stats(pl, &st);
	printf("%llu periods, %llu internal steps, %llu RHS evaluations, %llu stop events, "
	       "%llu rejected inputs: %ld allocations, %ld frees while stepping\n",
	       (unsigned long long)st.periods, (unsigned long long)st.internal_steps,
	       (unsigned long long)st.rhs_evals, (unsigned long long)st.stop_events,
	       (unsigned long long)st.rejected_inputs, allocations, frees);
	CHECK(saw_upper);
	CHECK(saw_lower_again);
	CHECK(st.stop_events >= 4);
	CHECK(st.rejected_inputs == 1);
	CHECK(st.periods == 14600);
	CHECK(allocations == 0);
	CHECK(frees == 0);
	pam_plant_destroy(pl);

	/* a stiff setup (h / M = 1e5 1/s, the damper on X_M' on a light arm):
	 * the real-time kind's shortened RK4 and backward Euler steps */
	pam_params_table5(&p);
	CHECK(pam_params_set(&p, "h", "1e5", &err) == PAM_OK);
	CHECK(pam_params_set(&p, "m_M", "1", &err) == PAM_OK);
	CHECK(pam_params_set(&p, "damper_velocity", "arm", &err) == PAM_OK);
	CHECK(pam_plant_create(&p, NULL, &pl, &err) == PAM_OK);
	pam_inputs_default(&p, &in);
	counting = 1;
	for (int k = 0; k < 3000; k++) {
		in.valve = k < 2000 ? PAM_VALVE_FILL : PAM_VALVE_EXHAUST;
		in.load_kg = k < 1000 ? 30.0 : 0.0;
		in.damper_engaged = k >= 1000;
		CHECK(pam_plant_step(pl, &in, k % 3 ? 1e-3 : 1e-2, &err) == PAM_OK);
	}
	counting = 0;
	pam_plant_get_stats(pl, &st);
	printf("stiff setup: %llu periods, %llu implicit steps, %llu shortened RK4 steps: "
	       "%ld allocations, %ld frees\n",
	       (unsigned long long)st.periods, (unsigned long long)st.implicit_steps,
	       (unsigned long long)st.split_steps, allocations, frees);
	CHECK(st.implicit_steps > 0);
	CHECK(allocations == 0);
	CHECK(frees == 0);
	pam_plant_destroy(pl);
	return 0;
}
