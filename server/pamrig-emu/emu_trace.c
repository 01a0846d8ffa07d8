/* emu_trace.c - the --trace CSV (emu_trace.h). */
#include <errno.h>
#include <string.h>

#include "emu_trace.h"

int emu_trace_open(struct emu *e, const char *path)
{
	if (!(e->trace = fopen(path, "w"))) {
		fprintf(stderr, "pamrig-emu: --trace %s: %s\n", path, strerror(errno));
		return -1;
	}
	fprintf(e->trace, "t_s,mono_ns,valve,u,damper,x_m,v_m_s,p_Pa,arm_m\n");
	return 0;
}

void emu_trace_row(struct emu *e, int64_t now, const struct pam_co_outputs *out)
{
	if (!e->trace)
		return;
	struct pam_outputs o;
	pam_plant_outputs(e->plant, &o);
	fprintf(e->trace, "%.6f,%lld,%d,%.6f,%d,%.9f,%.9f,%.3f,%.9f\n", o.t_s, (long long)now,
		out->valve, out->u, out->damper, o.x_m, o.v_m_s, o.p_Pa, o.arm_position_m);
}

void emu_trace_close(struct emu *e)
{
	if (e->trace)
		fclose(e->trace);
	e->trace = NULL;
}
