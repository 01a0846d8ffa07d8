/* soak_program.c - the soak controller's schedule and its trip recovery
 * (see soak_program.h). No DDS, no I/O: the controller loop turns each
 * soak_request into samples, the unit test drives it with synthetic states.
 */
#include <math.h>
#include <string.h>

#include "soak_program.h"

#define LIFT_FILL_S 4.0     /* the paper's scenario: FILL at 0 s, EXHAUST at 4 s */
#define LIFT_EXHAUST_S 3.0  /* the empty-valve lowering takes 1.13 s */
#define FAULT_APPROACH_S 1.5
#define SEPARATION_SETPOINT_M 0.8
#define FAULT_SETPOINT_M 0.6
#define BIAS_HOLD_S 2.0
#define AFTER_CLEAR_S 1.0
#define SEPARATION_WINDOW_S 1.0
#define AWAIT_TRIP_S 1.0
#define PLANT_RESET_SEEN_S 0.25  /* plant time after a PLANT_RESET */
#define PLANT_RESET_RETRY_S 1.0
#define PLANT_RESET_GIVE_UP_S 5.0

static uint64_t xorshift64s(uint64_t *s)
{
	uint64_t x = *s;
	x ^= x >> 12;
	x ^= x << 25;
	x ^= x >> 27;
	*s = x;
	return x * 0x2545F4914F6CDD1DULL;
}

double soak_random_setpoint(uint64_t *state)
{
	double f = (double)(xorshift64s(state) >> 11) * 0x1.0p-53; /* [0, 1) */
	return SOAK_SETPOINT_MIN_M + f * (SOAK_SETPOINT_MAX_M - SOAK_SETPOINT_MIN_M);
}

void soak_program_config_default(struct soak_program_config *c)
{
	memset(c, 0, sizeof *c);
	c->faults = SOAK_FAULT_SEPARATION | SOAK_FAULT_BIAS | SOAK_FAULT_PAUSE;
	c->fault_every_s = 60.0;
	c->watchdog_timeout_s = 0.1;
	c->pause_s = 0.3;
	c->bias_m = 0.004; /* 20 mm at the arm: the PID follows it, no monitor trips */
	c->setpoint_hold_s = 2.0;
	c->lift_lower = true;
	c->seed = 1;
	c->kp = 20.0; /* examples/pamhil-pid's gains */
	c->ki = 4.0;
	c->kd = 1.0;
}

const char *soak_step_name(const struct soak_step *s)
{
	switch (s->kind) {
	case SOAK_STEP_VALVE:
		return s->mode == pamhil_VALVE_FILL ? "lift (FILL)" : s->mode == pamhil_VALVE_EXHAUST ? "lower (EXHAUST)" : "valve";
	case SOAK_STEP_SETPOINT: return "set point";
	case SOAK_STEP_FAULT:
		return s->fault == pamhil_FAULT_LOAD_SEPARATION ? "fault: load separation"
		       : s->fault == pamhil_FAULT_SENSOR_BIAS ? "fault: position sensor bias"
		       : s->fault == pamhil_FAULT_CLEAR       ? "fault: clear"
							      : "fault";
	case SOAK_STEP_EXPECT: return "expect a trip";
	case SOAK_STEP_PAUSE: return "controller pause";
	case SOAK_STEP_AWAIT_TRIP: return "await the trip";
	}
	return "?";
}

static void add(struct soak_program *p, struct soak_step s)
{
	if (p->n_steps < SOAK_MAX_STEPS)
		p->steps[p->n_steps++] = s;
}

static void add_setpoint(struct soak_program *p, double x_m, double dur_s)
{
	add(p, (struct soak_step){.kind = SOAK_STEP_SETPOINT, .x_m = x_m, .dur_s = dur_s});
}

/* the next enabled fault in the rotation separation -> bias -> pause */
static unsigned next_fault(struct soak_program *p)
{
	static const unsigned order[3] = {SOAK_FAULT_SEPARATION, SOAK_FAULT_BIAS, SOAK_FAULT_PAUSE};
	for (unsigned i = 0; i < 3; i++) {
		unsigned f = order[(p->next_fault + i) % 3];
		if (p->cfg.faults & f) {
			p->cycle_fault = (p->next_fault + i) % 3;
			p->next_fault = (p->next_fault + i + 1) % 3;
			return f;
		}
	}
	return 0;
}

static void build_cycle(struct soak_program *p, double now_s)
{
	const struct soak_program_config *c = &p->cfg;
	p->n_steps = 0;
	p->cur = 0;
	p->step_started = false;
	if (c->lift_lower) {
		add(p, (struct soak_step){.kind = SOAK_STEP_VALVE, .mode = pamhil_VALVE_FILL, .dur_s = LIFT_FILL_S});
		add(p, (struct soak_step){.kind = SOAK_STEP_VALVE, .mode = pamhil_VALVE_EXHAUST, .dur_s = LIFT_EXHAUST_S});
	}
	for (int i = 0; i < SOAK_SETPOINTS_PER_CYCLE; i++)
		add_setpoint(p, soak_random_setpoint(&p->rng), c->setpoint_hold_s);
	p->fault_first = p->n_steps;
	p->fault_fired = false;
	if (c->faults == 0 || now_s - p->last_fault_s < c->fault_every_s)
		return;
	switch (next_fault(p)) {
	case SOAK_FAULT_SEPARATION:
		add_setpoint(p, SEPARATION_SETPOINT_M, FAULT_APPROACH_S);
		add(p, (struct soak_step){.kind = SOAK_STEP_EXPECT, .fault = pamhil_CAUSE_LOAD_SEPARATION,
					  .value = SEPARATION_WINDOW_S});
		add(p, (struct soak_step){.kind = SOAK_STEP_FAULT, .fault = pamhil_FAULT_LOAD_SEPARATION});
		add(p, (struct soak_step){.kind = SOAK_STEP_AWAIT_TRIP, .dur_s = AWAIT_TRIP_S});
		break;
	case SOAK_FAULT_BIAS:
		add_setpoint(p, FAULT_SETPOINT_M, FAULT_APPROACH_S);
		add(p, (struct soak_step){.kind = SOAK_STEP_FAULT, .fault = pamhil_FAULT_SENSOR_BIAS,
					  .channel = pamhil_SENSOR_POSITION, .value = c->bias_m});
		add_setpoint(p, FAULT_SETPOINT_M, BIAS_HOLD_S);
		add(p, (struct soak_step){.kind = SOAK_STEP_FAULT, .fault = pamhil_FAULT_CLEAR});
		add_setpoint(p, FAULT_SETPOINT_M, AFTER_CLEAR_S);
		break;
	case SOAK_FAULT_PAUSE:
		add_setpoint(p, FAULT_SETPOINT_M, FAULT_APPROACH_S);
		add(p, (struct soak_step){.kind = SOAK_STEP_EXPECT, .fault = pamhil_CAUSE_WATCHDOG,
					  .value = c->pause_s + 1.0});
		add(p, (struct soak_step){.kind = SOAK_STEP_PAUSE, .dur_s = c->pause_s});
		add(p, (struct soak_step){.kind = SOAK_STEP_AWAIT_TRIP, .dur_s = AWAIT_TRIP_S});
		break;
	default:
		break;
	}
}

void soak_program_init(struct soak_program *p, const struct soak_program_config *cfg, double now_s)
{
	memset(p, 0, sizeof *p);
	p->cfg = *cfg;
	p->rng = cfg->seed != 0 ? cfg->seed : 0x9E3779B97F4A7C15ULL;
	p->last_fault_s = now_s;
	p->expect_cause = -1;
	p->pid_last_t_sim_s = -1.0;
	p->rest_since_s = -1.0;
	build_cycle(p, now_s);
}

void soak_program_server_restarted(struct soak_program *p, double now_s)
{
	(void)now_s;
	p->recovery = SOAK_RUNNING;
	p->tripped_seen = false;
	p->pid_last_t_sim_s = -1.0;
}

static void advance(struct soak_program *p)
{
	p->cur++;
	p->step_started = false;
}

static void request_default(struct soak_request *rq)
{
	memset(rq, 0, sizeof *rq);
	rq->send = true;
	rq->mode = pamhil_VALVE_HOLD;
	rq->server_cmd = -1;
	rq->fault = -1;
	rq->expect_cause = -1;
	rq->trip_cause = -1;
}

/* trip edges and expectations; enters recovery on a trip */
static void watch_safety(struct soak_program *p, double now_s, const pamhil_PlantState *st,
			 struct soak_request *rq)
{
	if (p->expect_cause >= 0 && now_s > p->expect_until_s) {
		p->expectations_missed++;
		p->expect_cause = -1;
	}
	if (st == NULL)
		return;
	bool tripped = st->safety_state == pamhil_SAFETY_TRIPPED;
	if (tripped && !p->tripped_seen) {
		rq->trip_cause = st->safety_cause;
		rq->trip_expected = p->expect_cause == st->safety_cause;
		if (rq->trip_expected) {
			p->trips_expected++;
			p->expect_cause = -1;
		} else {
			p->trips_unexpected++;
		}
		if (p->recovery == SOAK_RUNNING) {
			p->recovery = SOAK_RECOVER_REST;
			p->trip_cause = st->safety_cause;
			p->rest_since_s = -1.0;
			p->recover_t0_s = now_s;
			/* after recovery: the step after the one that tripped; but a fault
			 * script is not resumed half way (its approach put the arm where the
			 * fault's trip is expected at once): the cycle ends there */
			if (p->cur >= p->fault_first) {
				p->cur = p->n_steps;
				if (!p->fault_fired)
					p->next_fault = p->cycle_fault; /* it never went out: the same fault next time */
			} else
				advance(p);
		}
	}
	if (!tripped && p->tripped_seen)
		rq->recovered = true;
	p->tripped_seen = tripped;
}

static void send_reset(struct soak_program *p, double now_s, struct soak_request *rq)
{
	rq->server_cmd = pamhil_SERVER_SAFETY_RESET;
	p->reset_sent_s = now_s;
	p->resets_sent++;
}

static void plant_reset(struct soak_program *p, double now_s, struct soak_request *rq)
{
	rq->server_cmd = pamhil_SERVER_PLANT_RESET;
	p->reset_sent_s = now_s;
	p->plant_reset_t0_s = now_s;
	p->plant_resets++;
	p->recovery = SOAK_RECOVER_PLANT_RESET;
}

static void recover(struct soak_program *p, double now_s, const pamhil_PlantState *st,
		    struct soak_request *rq)
{
	rq->mode = pamhil_VALVE_HOLD; /* blocked or overridden, but it feeds the watchdog */
	if (st == NULL)
		return;
	bool tripped = st->safety_state == pamhil_SAFETY_TRIPPED;
	switch (p->recovery) {
	case SOAK_RECOVER_REST:
		if (!tripped) { /* cleared by somebody else (a plant reset, a new server) */
			p->recovery = SOAK_RUNNING;
			return;
		}
		if (fabs(st->arm_velocity_m_s) < SOAK_REST_SPEED_M_S) {
			if (p->rest_since_s < 0.0)
				p->rest_since_s = now_s;
		} else {
			p->rest_since_s = -1.0;
		}
		if (p->rest_since_s >= 0.0 && now_s - p->rest_since_s >= SOAK_REST_TIME_S) {
			send_reset(p, now_s, rq);
			p->recovery = SOAK_RECOVER_RESET;
		}
		break;
	case SOAK_RECOVER_RESET:
		if (!tripped) {
			p->recoveries++;
			/* A plant reset puts the load back and clears every fault. Not
			 * needed after a watchdog trip (the arm was held), unless a fault
			 * is still in force: a trip that cut a fault script short skipped
			 * its FAULT_CLEAR (a position bias left on reads 4 mm at the lower
			 * stop), or a separation was applied while tripped. */
			if (p->trip_cause != pamhil_CAUSE_WATCHDOG || st->faults != 0)
				plant_reset(p, now_s, rq);
			else
				p->recovery = SOAK_RUNNING; /* the arm was held: go on from there */
		} else if (now_s - p->recover_t0_s > SOAK_RESET_GIVE_UP_S) {
			rq->reset_gave_up = true;
			plant_reset(p, now_s, rq); /* a plant reset re-initialises the safety layer too */
		} else if (now_s - p->reset_sent_s >= SOAK_RESET_RETRY_S) {
			send_reset(p, now_s, rq);
		}
		break;
	case SOAK_RECOVER_PLANT_RESET:
		if (st->t_sim_s < PLANT_RESET_SEEN_S && !tripped) {
			p->recovery = SOAK_RUNNING;
			p->pid_last_t_sim_s = -1.0;
		} else if (now_s - p->plant_reset_t0_s >= PLANT_RESET_GIVE_UP_S) {
			p->recovery = SOAK_RUNNING;
		} else if (now_s - p->reset_sent_s >= PLANT_RESET_RETRY_S) {
			rq->server_cmd = pamhil_SERVER_PLANT_RESET;
			p->reset_sent_s = now_s;
		}
		break;
	case SOAK_RUNNING:
		break;
	}
}

static double pid_dt(struct soak_program *p, const pamhil_PlantState *st)
{
	double dt = p->pid_last_t_sim_s < 0.0 ? 0.0 : st->t_sim_s - p->pid_last_t_sim_s;
	p->pid_last_t_sim_s = st->t_sim_s;
	return dt > 0.0 && dt < 0.1 ? dt : 0.0; /* a plant reset or a new server: restart */
}

void soak_program_tick(struct soak_program *p, double now_s, const pamhil_PlantState *st,
		       struct soak_request *rq)
{
	request_default(rq);
	watch_safety(p, now_s, st, rq);
	if (p->recovery != SOAK_RUNNING) {
		recover(p, now_s, st, rq);
		return;
	}
	/* steps that take no time run in the same tick as the next one */
	for (int guard = 0; guard < SOAK_MAX_STEPS + 2; guard++) {
		if (p->cur >= p->n_steps) {
			p->cycles++;
			build_cycle(p, now_s);
		}
		struct soak_step *s = &p->steps[p->cur];
		if (!p->step_started) {
			p->step_started = true;
			p->step_t0_s = now_s;
			if (rq->note == NULL)
				rq->note = soak_step_name(s);
			if (s->kind == SOAK_STEP_SETPOINT) {
				pid_init(&p->pid, s->x_m, p->cfg.kp, p->cfg.ki, p->cfg.kd);
				p->pid_last_t_sim_s = -1.0;
			}
		}
		double age = now_s - p->step_t0_s;
		switch (s->kind) {
		case SOAK_STEP_VALVE:
			rq->mode = s->mode;
			if (age >= s->dur_s)
				advance(p);
			return;
		case SOAK_STEP_SETPOINT:
			if (st != NULL) {
				rq->mode = pamhil_VALVE_PROPORTIONAL;
				rq->u = pid_update(&p->pid, st->arm_position_m, st->arm_velocity_m_s, pid_dt(p, st));
			}
			if (age >= s->dur_s)
				advance(p);
			return;
		case SOAK_STEP_FAULT:
			rq->fault = s->fault;
			rq->fault_value = s->value;
			rq->fault_channel = s->channel;
			p->faults_injected++;
			p->last_fault_s = now_s;
			p->fault_fired = true;
			advance(p);
			continue;
		case SOAK_STEP_EXPECT:
			rq->expect_cause = s->fault;
			rq->expect_window_s = s->value;
			p->expect_cause = s->fault;
			p->expect_until_s = now_s + s->value;
			advance(p);
			continue;
		case SOAK_STEP_PAUSE:
			rq->send = false;
			if (!p->fault_fired)
				p->last_fault_s = now_s; /* the pause is this slot's fault */
			p->fault_fired = true;
			if (age >= s->dur_s)
				advance(p);
			return;
		case SOAK_STEP_AWAIT_TRIP:
			if (age >= s->dur_s)
				advance(p);
			return;
		}
	}
}
