/* RT-SAFE */
/* backend_model.c - the backends whose machine is the model: sim (the wall
 * clock) and lockstep (plant time only). See hil_backend.h. */
#include <string.h>

#include "backend_impl.h"
#include "hil_noise.h"

#define ALL_FAULTS ((1u << HIL_FAULT_KIND_COUNT) - 1u)

/* The period index is the state's: the measurement at a period's start and
 * the sample at the end of the one before are the same reading. */
double hil_sensor_noise(const struct hil_core *c, int channel)
{
	double sigma = c->faults.noise_sigma[channel];
	if (!(sigma > 0.0))
		return 0.0;
	return sigma * hil_noise_normal(c->cfg.noise_seed, (uint32_t)channel, c->period);
}

void hil_measure_model(const struct hil_core *c, struct hil_measurement *m)
{
	const struct hil_fault_state *fs = &c->faults;
	const struct pam_outputs *o = &c->plant_out;
	m->x_m = o->x_m + fs->bias[HIL_SENSOR_POSITION];
	m->v_m_s = o->v_m_s;
	m->a_m_s2 = o->a_m_s2;
	m->accel_valid = true;
	m->measured = false;
	m->p_Pa = o->p_Pa + fs->bias[HIL_SENSOR_PRESSURE];
	/* noise on the readings x and p (x', x'' are the plant's, as a bias leaves them) */
	if (fs->noise_sigma[HIL_SENSOR_POSITION] > 0.0)
		m->x_m += hil_sensor_noise(c, HIL_SENSOR_POSITION);
	if (fs->noise_sigma[HIL_SENSOR_PRESSURE] > 0.0)
		m->p_Pa += hil_sensor_noise(c, HIL_SENSOR_PRESSURE);
	if (fs->stuck[HIL_SENSOR_POSITION]) {
		m->x_m = fs->stuck_value[HIL_SENSOR_POSITION];
		m->v_m_s = 0.0; /* a frozen transducer shows no motion */
		m->a_m_s2 = 0.0;
	}
	if (fs->stuck[HIL_SENSOR_PRESSURE])
		m->p_Pa = fs->stuck_value[HIL_SENSOR_PRESSURE];
}

/* The watchdog judges the controller's silence, not the server's: time in
 * which the server itself did not run (a late wake: a hypervisor stall of the
 * whole machine freezes the controller too, and its next command is just
 * behind) does not count. A dead controller's age still grows at wall-clock
 * speed. */
double hil_command_age_wall_s(const struct hil_core *c, int64_t now_ns)
{
	if (!c->have_command)
		return -1.0;
	return (double)(now_ns - c->last_command_ns - c->stalled_since_command_ns) * 1e-9;
}

/* DDS's deadline timer runs on wall-clock time too: after a stall of the
 * server it fires although the controller is alive; it counts once half the
 * timeout has passed by the stall-corrected age */
bool hil_deadline_missed_wall(const struct hil_core *c, const struct hil_period_in *in,
			      double command_age_s)
{
	return in->deadline_missed && command_age_s > 0.5 * c->cfg.safety.watchdog_timeout_s;
}

/* lockstep: plant time, so that a run is reproducible */
static double command_age_plant_s(const struct hil_core *c, int64_t now_ns)
{
	(void)now_ns;
	if (!c->have_command)
		return -1.0;
	return (double)(c->period - c->last_command_period) * c->cfg.period_s;
}

static void no_read(struct hil_backend *b, int64_t now_ns, struct hil_backend_status *st)
{
	(void)b;
	(void)now_ns;
	memset(st, 0, sizeof *st);
}

/* the plant step is the actuator: nothing to send */
static void no_write(struct hil_backend *b, const struct pam_inputs *applied, int64_t now_ns)
{
	(void)b;
	(void)applied;
	(void)now_ns;
}

static void no_close(struct hil_backend *b)
{
	(void)b;
}

static void model_measure(struct hil_core *c, const struct hil_period_in *in,
			  struct hil_measurement *m)
{
	(void)in;
	hil_measure_model(c, m);
}

/* the sample carries the state at the end of the period */
static void model_measure_after_step(struct hil_core *c, struct hil_measurement *m)
{
	hil_measure_model(c, m);
}

static void sim_safety_inputs(const struct hil_core *c, const struct hil_period_in *in,
			      const struct hil_measurement *m, struct pam_safety_inputs *si)
{
	(void)m;
	si->t_s = hil_plant_time_s(c);
	si->deadline_missed = hil_deadline_missed_wall(c, in, si->command_age_s);
	si->residual_x_m = 0.0;
}

/* the DDS deadline runs on the wall clock, which lockstep does not follow */
static void lockstep_safety_inputs(const struct hil_core *c, const struct hil_period_in *in,
				   const struct hil_measurement *m, struct pam_safety_inputs *si)
{
	(void)in;
	(void)m;
	si->t_s = hil_plant_time_s(c);
	si->deadline_missed = false;
	si->residual_x_m = 0.0;
}

const struct hil_backend_ops hil_backend_sim = {
	.name = "sim",
	.mode = HIL_MODE_SIM,
	.steps_on_request = false,
	.plant_resettable = true,
	.faults_possible = ALL_FAULTS,
	.needs_security = false,
	.has_can_bus = false,
	.measures_sensors = false,
	.open_phase = NULL,
	.open = NULL,
	.close = no_close,
	.read = no_read,
	.write = no_write,
	.measure = model_measure,
	.measure_after_step = model_measure_after_step,
	.command_age_s = hil_command_age_wall_s,
	.safety_inputs = sim_safety_inputs,
};

const struct hil_backend_ops hil_backend_lockstep = {
	.name = "lockstep",
	.mode = HIL_MODE_LOCKSTEP,
	.steps_on_request = true,
	.plant_resettable = true,
	.faults_possible = ALL_FAULTS,
	.needs_security = false,
	.has_can_bus = false,
	.measures_sensors = false,
	.open_phase = NULL,
	.open = NULL,
	.close = no_close,
	.read = no_read,
	.write = no_write,
	.measure = model_measure,
	.measure_after_step = model_measure_after_step,
	.command_age_s = command_age_plant_s,
	.safety_inputs = lockstep_safety_inputs,
};
