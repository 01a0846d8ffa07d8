/* recorder.c - CSV of every period (see recorder.h). Pressures in gauge MPa
 * as everywhere at the edges; the "true_" columns are the plant's own values
 * (sim) or the digital twin's (rig), the others what the sensors report.
 * Every number as %.17g: it reads back to the same double, so a recording is
 * the exact state sequence (tests/integration/test_golden_lockstep.py).
 */
#include <errno.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "recorder.h"

static const char header[] =
	"period,t_s,t_mono_ns,x_m,v_m_s,a_m_s2,pressure_MPa_gauge,force_N,arm_position_m,"
	"arm_velocity_m_s,arm_accel_m_s2,true_x_m,true_pressure_MPa_gauge,load_kg,operator_force_N,"
	"valve_mode,valve_u,damper,contact,safety_state,safety_cause,last_valve_seq,"
	"last_operator_seq,faults,measured,residual_x_m,residual_pressure_MPa";

const char *recorder_header(void)
{
	return header;
}

int recorder_open(struct recorder *r, const char *path, char *msg, size_t len)
{
	if (r->f != NULL)
		recorder_close(r);
	r->f = fopen(path, "w");
	if (r->f == NULL) {
		snprintf(msg, len, "record %s: %s", path, strerror(errno));
		return -1;
	}
	r->buf = malloc(1 << 20);
	if (r->buf != NULL)
		setvbuf(r->f, r->buf, _IOFBF, 1 << 20);
	snprintf(r->path, sizeof r->path, "%s", path);
	r->rows = 0;
	fprintf(r->f, "%s\n", header);
	return 0;
}

bool recorder_active(const struct recorder *r)
{
	return r->f != NULL;
}

void recorder_write(struct recorder *r, const struct hil_sample *s, double p_atm_Pa)
{
	if (r->f == NULL)
		return;
	fprintf(r->f,
		"%" PRIu64 ",%.17g,%" PRId64 ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
		"%.17g,%.17g,%.17g,%d,%.17g,%d,%d,%d,%d,%" PRIu64 ",%" PRIu64 ",%u,%d,%.17g,%.17g\n",
		s->period, s->t_s, s->t_mono_ns, s->x_m, s->v_m_s, s->a_m_s2, (s->p_Pa - p_atm_Pa) / 1e6,
		s->force_N, s->arm_position_m, s->arm_velocity_m_s, s->arm_accel_m_s2, s->true_x_m,
		(s->true_p_Pa - p_atm_Pa) / 1e6, s->load_kg, s->operator_force_N, s->valve_mode,
		s->valve_u, s->damper_engaged, s->contact, s->safety_state, s->safety_cause,
		s->last_valve_seq, s->last_operator_seq, s->faults, s->measured, s->residual_x_m,
		s->residual_p_Pa / 1e6);
	r->rows++;
}

void recorder_close(struct recorder *r)
{
	if (r->f == NULL)
		return;
	fclose(r->f);
	r->f = NULL;
	free(r->buf);
	r->buf = NULL;
}
