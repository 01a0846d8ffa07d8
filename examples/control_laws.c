/* control_laws.c - bang-bang with hysteresis and PID with anti-windup
 * (control_laws.h).
 */
#include <math.h>

#include "control_laws.h"
#include "pamhil.h"

void bangbang_init(struct bangbang *b, double setpoint_m, double band_m, double lead_s)
{
	b->setpoint_m = setpoint_m;
	b->band_m = band_m;
	b->lead_s = lead_s;
	b->mode = pamhil_VALVE_HOLD;
	b->switches = 0;
}

int32_t bangbang_update(struct bangbang *b, double x_m, double v_m_s)
{
	return bangbang_update_to(b, b->setpoint_m, x_m, v_m_s);
}

int32_t bangbang_update_to(struct bangbang *b, double target_m, double x_m, double v_m_s)
{
	double predicted_error = target_m - (x_m + b->lead_s * v_m_s);
	double error = target_m - x_m;
	int32_t next = b->mode;
	switch (b->mode) {
	case pamhil_VALVE_FILL:
		if (predicted_error <= 0.0)
			next = pamhil_VALVE_HOLD;
		break;
	case pamhil_VALVE_EXHAUST:
		if (predicted_error >= 0.0)
			next = pamhil_VALVE_HOLD;
		break;
	default: /* HOLD: act only once the arm leaves the band */
		if (error > b->band_m && predicted_error > 0.0)
			next = pamhil_VALVE_FILL;
		else if (error < -b->band_m && predicted_error < 0.0)
			next = pamhil_VALVE_EXHAUST;
		break;
	}
	if (next != b->mode)
		b->switches++;
	b->mode = next;
	return next;
}

void pid_init(struct pid *p, double setpoint_m, double kp, double ki, double kd)
{
	p->setpoint_m = setpoint_m;
	p->kp = kp;
	p->ki = ki;
	p->kd = kd;
	p->integral_m_s = 0.0;
	p->integral_band_m = 0.05;
	p->u_min = -1.0;
	p->u_max = 1.0;
	p->saturated = false;
}

/* e: the position error, v_err: the velocity the D term damps */
static double pid_step(struct pid *p, double e, double v_err, double dt_s)
{
	double u_free = p->kp * e + p->ki * p->integral_m_s - p->kd * v_err;
	bool high = u_free > p->u_max, low = u_free < p->u_min;
	/* integrate near the set point, unless that would push a saturated
	 * output further */
	if (dt_s > 0.0 && fabs(e) <= p->integral_band_m && !(high && e > 0.0) && !(low && e < 0.0))
		p->integral_m_s += e * dt_s;
	double u = p->kp * e + p->ki * p->integral_m_s - p->kd * v_err;
	p->saturated = u > p->u_max || u < p->u_min;
	if (u > p->u_max)
		u = p->u_max;
	if (u < p->u_min)
		u = p->u_min;
	return u;
}

double pid_update(struct pid *p, double x_m, double v_m_s, double dt_s)
{
	return pid_step(p, p->setpoint_m - x_m, v_m_s, dt_s);
}

double pid_update_to(struct pid *p, double target_m, double v_ref_m_s, double x_m, double v_m_s,
		     double dt_s)
{
	return pid_step(p, target_m - x_m, v_m_s - v_ref_m_s, dt_s);
}
