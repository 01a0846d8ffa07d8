/* test_rig_core.c - pamhild's rig path on the host, without a socket: the
 * per-period core (hil_core in rig mode, with the safety layer) on the rig
 * master, talking over an in-memory bus to a CiA 401 node whose plant is a
 * second libpamplant instance, as pamrig-emu is. The node's answers reach
 * the master on a schedule: every period (a punctual node), or late and in
 * bursts (a node that answers after the master's rx now and then, or stalls
 * for a few periods and then answers every SYNC at once), which is what the
 * qemu guest tests see under TCG.
 *
 * What must hold whatever the schedule: the paper's lift-lower cycle runs
 * without a safety trip (samples that arrive together must not look like a
 * jump in velocity: the load-separation monitor would read a false load
 * drop), and a real load separation at the node is still caught at once.
 * Suite "canframe" (host, no CAN needed).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "backend_rig.h"
#include "can_config.h"
#include "canopen401.h"
#include "hil_core.h"
#include "pam_plant.h"
#include "pam_safety.h"
#include "rig_master.h"
#include "rig_node.h"

#define MS 1000000LL
#define PERIOD_S 1e-3
#define BUS_MAX 512

/* when the node's answers reach the master */
enum schedule {
	SCHED_PUNCTUAL,  /* the answer to SYNC k before the rx of period k+1 */
	SCHED_ALTERNATE, /* every other answer one period late: 0, 2, 0, 2 ... per rx */
	SCHED_STALLS,    /* every 50 periods nothing for 4, then 5 answers at once */
	SCHED_LONG_STALL, /* 40 periods without an answer mid-lift, then all at once
			   * (a TCG vCPU descheduled; a node that misses SYNCs) */
	SCHED_JITTER,    /* the node's lag jumps between 0 and 12 periods at random:
			  * answers arrive 0..13 per rx, not one per period elapsed
			  * (what the TCG guest showed when the host was busy) */
};

struct rig {
	struct pam_can_config cfg;
	struct pam_params params;
	struct hil_core core;
	struct pam_rig_master *m;        /* the core's rig backend owns it */
	struct pam_rig_node node;
	struct pam_plant *plant; /* the node's */
	double node_load_kg;
	struct canfd_frame bus[BUS_MAX]; /* node -> master, not yet delivered */
	int nbus;
	long bus_sync[BUS_MAX];          /* the SYNC (period) each frame answers */
	long delivered_upto;             /* SCHED_JITTER: answers to SYNCs <= this are out */
	unsigned rand_state;
	uint64_t valve_seq;
	/* what happened */
	unsigned trips;
	int first_cause;
	double first_trip_t_s;
	double max_arm_m;
	double min_load_margin_kg;       /* min of load estimate - baseline (valid ones) */
	long k;                          /* the period being run */
};

static void rig_init(struct rig *r)
{
	char msg[200];
	struct pam_error err;
	memset(r, 0, sizeof *r);
	pam_can_config_default(&r->cfg);
	assert_int_equal(pam_can_config_set(&r->cfg, "node_id", "5", msg, sizeof msg), 0);
	/* the node's plant steps 1 ms per SYNC (pamrig-emu --period-ms 1) */
	assert_int_equal(pam_can_config_set(&r->cfg, "velocity_period_ms", "1", msg, sizeof msg), 0);
	/* stalls are the test, not a stale-data fault */
	assert_int_equal(pam_can_config_set(&r->cfg, "pdo_stale_syncs", "100", msg, sizeof msg), 0);
	assert_int_equal(pam_can_config_validate(&r->cfg, msg, sizeof msg), 0);
	pam_params_table5(&r->params);

	static const struct hil_backend_ops *const rig_only[] = {&hil_backend_rig, NULL};
	struct hil_core_config hc = {
		.period_s = PERIOD_S,
		.mode = HIL_MODE_RIG,
		.backends = rig_only,
		.safety_enabled = true,
		.shutdown_valve_mode = PAM_VALVE_HOLD,
	};
	hil_core_safety_defaults(&hc.safety, &r->params, PERIOD_S);
	hc.shutdown_valve_mode = hc.safety.safe_valve_mode;
	assert_int_equal(hil_core_init(&r->core, &hc, &r->params, &err), PAM_OK);

	assert_int_equal(pam_rig_master_create(&r->cfg, &r->m, msg, sizeof msg), 0);
	assert_int_equal(hil_rig_backend_attach(&r->core.backend, r->m, msg, sizeof msg), 0);
	pam_rig_master_start(r->m, 0);
	struct pam_co_map map;
	pam_can_config_to_map(&r->cfg, &map);
	pam_rig_node_init(&r->node, &map);
	r->bus_sync[r->nbus] = -1;
	pam_rig_node_boot(&r->node, &r->bus[r->nbus++]);
	r->delivered_upto = -1;
	r->rand_state = 2026;
	assert_int_equal(pam_plant_create(&r->params, NULL, &r->plant, &err), PAM_OK);
	r->node_load_kg = r->params.manip.load_kg;
	r->first_cause = -1;
	r->min_load_margin_kg = INFINITY;
}

static void rig_fini(struct rig *r)
{
	pam_plant_destroy(r->plant);
	r->core.backend.ops->close(&r->core.backend);
	hil_core_fini(&r->core);
}

/* deterministic pseudo-random numbers (a LCG): the same run every time */
static unsigned next_rand(struct rig *r)
{
	r->rand_state = r->rand_state * 1103515245u + 12345u;
	return (r->rand_state >> 16) & 0x7fff;
}

/* the newest SYNC (period) whose answers reach the master at period k */
static long deliver_upto(struct rig *r, enum schedule s, long k)
{
	switch (s) {
	case SCHED_PUNCTUAL: return k - 1;
	case SCHED_ALTERNATE: return k % 2 == 0 ? k - 1 : k - 2;
	case SCHED_STALLS: return k % 50 < 46 ? k - 1 : k - 1 - (k % 50 - 45);
	case SCHED_LONG_STALL: return k < 700 || k >= 740 ? k - 1 : 698;
	case SCHED_JITTER: {
		long upto = k - 1 - (long)(next_rand(r) % 13);
		if (upto > r->delivered_upto)
			r->delivered_upto = upto;
		return r->delivered_upto;
	}
	}
	return k - 1;
}

/* the node: every frame of the period's tx; at the SYNC apply the latched
 * outputs, step its plant one period, answer with TPDO1 + TPDO2 */
static void node_receive(struct rig *r, const struct canfd_frame *tx, int ntx)
{
	for (int i = 0; i < ntx; i++) {
		if (pam_rig_node_handle(&r->node, &tx[i]) != PAM_NODE_EV_SYNC)
			continue;
		const struct pam_co_outputs *o = pam_rig_node_apply(&r->node);
		struct pam_inputs in;
		struct pam_error err;
		pam_inputs_default(&r->params, &in);
		in.valve = (enum pam_valve_mode)o->valve;
		in.valve_u = o->u;
		in.damper_engaged = o->damper;
		in.load_kg = r->node_load_kg;
		assert_int_equal(pam_plant_step(r->plant, &in, PERIOD_S, &err), PAM_OK);
		if (!pam_rig_node_operational(&r->node))
			continue;
		const struct pam_state *s = pam_plant_state(r->plant);
		struct pam_co_inputs ci = {
			.lower_stop = s->contact == PAM_CONTACT_LOWER,
			.upper_stop = s->contact == PAM_CONTACT_UPPER,
			.damper = o->damper,
			.pressure_Pa = pam_can_pressure_from_abs_Pa(&r->cfg, s->p_Pa),
			.position_m = pam_can_position_from_contraction_m(&r->cfg, s->x_m),
		};
		assert_true(r->nbus + 2 <= BUS_MAX);
		pam_rig_node_tpdos(&r->node, &ci, &r->bus[r->nbus], &r->bus[r->nbus + 1]);
		r->bus_sync[r->nbus] = r->bus_sync[r->nbus + 1] = r->k;
		r->nbus += 2;
	}
}

/* One period as pamhild's RT loop runs it (rt_loop.c: the backend's read,
 * the core, the master's tx). valve < 0: no new command this period. */
static void rig_period(struct rig *r, enum schedule sched, long k, int valve)
{
	int64_t t = (int64_t)k * MS;
	r->k = k;
	if (k % 100 == 0) {
		assert_true(r->nbus < BUS_MAX);
		r->bus_sync[r->nbus] = k - 1; /* goes with the answers before it */
		pam_rig_node_heartbeat(&r->node, &r->bus[r->nbus++]);
	}
	/* the frames due, in order; the rest stays on the bus */
	long upto = deliver_upto(r, sched, k);
	int kept = 0;
	for (int i = 0; i < r->nbus; i++) {
		if (r->bus_sync[i] <= upto) {
			pam_rig_master_handle_frame(r->m, &r->bus[i], t);
		} else {
			r->bus[kept] = r->bus[i];
			r->bus_sync[kept++] = r->bus_sync[i];
		}
	}
	r->nbus = kept;
	pam_rig_master_update(r->m, t);

	/* rt_loop.c's take_inputs: the backend's read (the master has no
	 * socket: its rx takes nothing, the frames above are its input) */
	struct hil_period_in in;
	struct hil_period_out out;
	struct hil_backend_status bst;
	memset(&in, 0, sizeof in);
	in.now_ns = t;
	r->core.backend.ops->read(&r->core.backend, t, &bst);
	const struct pam_rig_measurement *ms = pam_rig_master_measurement(r->m);
	struct hil_valve_cmd vc = {.seq = ++r->valve_seq, .source_time_ns = t, .mode = valve};
	if (valve >= 0)
		in.valve = &vc;

	hil_core_period(&r->core, &in, &out);
	for (unsigned i = 0; i < out.n_events; i++) {
		if (out.safety_event[i].to != PAM_SAFETY_TRIPPED)
			continue;
		if (r->trips++ == 0) {
			r->first_cause = out.safety_event[i].cause;
			r->first_trip_t_s = out.sample.t_s;
		}
	}
	if (ms->valid && ms->arm_m > r->max_arm_m)
		r->max_arm_m = ms->arm_m;
	const struct pam_safety_output *so = &r->core.safety_out;
	if (so->load_estimate_valid && so->load_estimate_kg - so->load_baseline_kg < r->min_load_margin_kg)
		r->min_load_margin_kg = so->load_estimate_kg - so->load_baseline_kg;

	const struct pam_inputs *a = hil_core_applied(&r->core);
	struct pam_rig_command rc = {.valve_mode = a->valve, .valve_u = a->valve_u,
				     .damper = a->damper_engaged};
	struct canfd_frame tx[PAM_RIG_TX_MAX];
	int bad, ntx = pam_rig_master_build_tx(r->m, &rc, t, tx, &bad);
	pam_rig_master_sync_sent(r->m, t);
	node_receive(r, tx, ntx);
}

/* HOLD until the node is up (0.5 s), then the paper's cycle: FILL for 4 s,
 * EXHAUST for 4 s; the controller writes every 5 periods (200 Hz). A load
 * separation at the node at separate_at_s after the FILL (< 0: none). */
static void run_lift_lower(struct rig *r, enum schedule sched, double separate_at_s)
{
	const long start = 500, exhaust = start + 4000, end = exhaust + 4000;
	for (long k = 0; k < end; k++) {
		int valve = k < start ? PAM_VALVE_HOLD : k < exhaust ? PAM_VALVE_FILL : PAM_VALVE_EXHAUST;
		if (separate_at_s >= 0.0 && k == start + (long)lround(separate_at_s / PERIOD_S))
			r->node_load_kg = 0.0;
		rig_period(r, sched, k, k % 5 == 0 ? valve : -1);
	}
}

static void lift_lower_no_trip(enum schedule sched, const char *what)
{
	struct rig r;
	rig_init(&r);
	run_lift_lower(&r, sched, -1.0);
	const struct pam_rig_status *st = pam_rig_master_status(r.m);
	printf("# %s: %u trips (first: %s at %.3f s), load estimate >= baseline %+.2f kg, "
	       "max X_M %.4f m, %llu samples, %llu SYNCs\n",
	       what, r.trips, r.first_cause >= 0 ? pam_trip_cause_name(r.first_cause) : "none",
	       r.first_trip_t_s, r.min_load_margin_kg, r.max_arm_m,
	       (unsigned long long)pam_rig_master_measurement(r.m)->samples,
	       (unsigned long long)r.node.c.syncs);
	assert_true(st->ready);
	assert_int_equal(r.trips, 0);
	/* the estimate stays as good as with a punctual node (-3.5 kg during
	 * the lift's acceleration): well clear of separation_drop_kg (10) */
	assert_true(r.min_load_margin_kg > -5.0);
	/* the arm went up (Table 5: 1.20 m): the run is the real cycle */
	assert_true(r.max_arm_m > 1.1 && r.max_arm_m < 1.3);
	rig_fini(&r);
}

static void test_punctual_node_no_trip(void **state)
{
	(void)state;
	lift_lower_no_trip(SCHED_PUNCTUAL, "punctual node");
}

static void test_late_answers_no_trip(void **state)
{
	(void)state;
	lift_lower_no_trip(SCHED_ALTERNATE, "every other answer one period late");
}

static void test_stalled_node_no_trip(void **state)
{
	(void)state;
	lift_lower_no_trip(SCHED_STALLS, "node stalls 4 periods in 50");
}

static void test_jittery_node_no_trip(void **state)
{
	(void)state;
	lift_lower_no_trip(SCHED_JITTER, "node lag 0..12 periods at random");
}

/* a real separation at the node while lifting: caught within a few periods
 * even when the answers come in bursts */
static void separation_caught(enum schedule sched, const char *what)
{
	struct rig r;
	rig_init(&r);
	const double at_s = 0.6; /* mid-lift, moving fast */
	run_lift_lower(&r, sched, at_s);
	double t_sep = 0.5 + at_s; /* plant time: the cycle starts at period 500 */
	printf("# %s: separation at %.3f s: first trip %s at %.3f s (%u trips)\n", what, t_sep,
	       r.first_cause >= 0 ? pam_trip_cause_name(r.first_cause) : "none", r.first_trip_t_s,
	       r.trips);
	assert_int_equal(r.first_cause, PAM_CAUSE_LOAD_SEPARATION);
	assert_true(r.first_trip_t_s > t_sep);
	assert_true(r.first_trip_t_s < t_sep + 0.010);
	rig_fini(&r);
}

static void test_separation_caught_punctual(void **state)
{
	(void)state;
	separation_caught(SCHED_PUNCTUAL, "punctual node");
}

static void test_separation_caught_late(void **state)
{
	(void)state;
	separation_caught(SCHED_ALTERNATE, "every other answer one period late");
}

/* 40 periods without a sample, then 40 at once: 40 ms of motion in one
 * period must not read as an acceleration (a false load drop). The residual
 * to the twin grows meanwhile (~8 mm of contraction at this speed), which
 * is the residual monitor's business: its debounce is raised here so that
 * only the separation monitor is on trial. */
static void test_long_stall_no_separation(void **state)
{
	(void)state;
	struct rig r;
	rig_init(&r);
	r.core.cfg.safety.residual_debounce = 1000;
	run_lift_lower(&r, SCHED_LONG_STALL, -1.0);
	printf("# 40-period stall mid-lift: %u trips (first: %s at %.3f s), load estimate >= "
	       "baseline %+.2f kg\n", r.trips,
	       r.first_cause >= 0 ? pam_trip_cause_name(r.first_cause) : "none", r.first_trip_t_s,
	       r.min_load_margin_kg);
	assert_int_equal(r.trips, 0);
	assert_true(r.min_load_margin_kg > -5.0);
	rig_fini(&r);
}

static void test_separation_caught_stalls(void **state)
{
	(void)state;
	separation_caught(SCHED_STALLS, "node stalls 4 periods in 50");
}

static void test_separation_caught_jitter(void **state)
{
	(void)state;
	separation_caught(SCHED_JITTER, "node lag 0..12 periods at random");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_punctual_node_no_trip),
		cmocka_unit_test(test_late_answers_no_trip),
		cmocka_unit_test(test_stalled_node_no_trip),
		cmocka_unit_test(test_long_stall_no_separation),
		cmocka_unit_test(test_jittery_node_no_trip),
		cmocka_unit_test(test_separation_caught_punctual),
		cmocka_unit_test(test_separation_caught_late),
		cmocka_unit_test(test_separation_caught_stalls),
		cmocka_unit_test(test_separation_caught_jitter),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
