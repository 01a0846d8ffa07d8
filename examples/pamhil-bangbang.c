/* pamhil-bangbang.c - example controller: holds the arm position X_M at a
 * set point with the on/off valve (FILL / HOLD / EXHAUST and a hysteresis
 * band), over the pamhil DDS topics only. It follows the server's
 * Reference position when one is published (SETPOINT_M where none holds). Works against pamhild in sim and
 * lockstep modes; prints a summary at the end.
 *
 *   pamhil-bangbang SETPOINT_M [--band M] [--lead S] [--json]
 *                   [--rig-id N] [--domain N] [--rate HZ] [--duration S] [--priority N] [--security DIR/NAME] [--reset]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "control_laws.h"
#include "pamhil_client.h"
#include "pamhil_track.h"

#define SETPOINT_MAX_M 2.0

struct bangbang_run {
	struct bangbang law;
	struct pamhil_track *track;
};

/* toward the server's Reference when one holds, else the set point */
static void control(void *ctx, const pamhil_PlantState *st, const pamhil_Reference *ref,
		    double dt_s, int32_t *mode, double *u)
{
	struct bangbang_run *r = ctx;
	(void)dt_s;
	*mode = ref != NULL ? bangbang_update_to(&r->law, ref->position_m, st->arm_position_m,
						 st->arm_velocity_m_s)
			    : bangbang_update(&r->law, st->arm_position_m, st->arm_velocity_m_s);
	*u = 0.0;
}

static void observe(void *ctx, const pamhil_PlantState *st, const pamhil_Reference *ref)
{
	struct bangbang_run *r = ctx;
	pamhil_track_add_ref(r->track, st->t_sim_s, st->arm_position_m, ref);
}

static int usage(const char *prog)
{
	fprintf(stderr, "usage: %s SETPOINT_M [--band M] [--lead S] [--json] [--rig-id N] "
			"[--domain N] [--rate HZ] [--duration S] [--timeout S] [--priority N] [--security DIR/NAME] [--reset]\n",
		prog);
	return PAMHIL_EXIT_USAGE;
}

int main(int argc, char **argv)
{
	struct pamhil_client_opts opts;
	pamhil_client_opts_default(&opts);
	double setpoint = -1.0, band = 0.01, lead = 0.1;
	bool json = false, have_setpoint = false;
	for (int i = 1; i < argc; i++) {
		int r = pamhil_client_parse_opt(&opts, argc, argv, &i);
		if (r < 0)
			return PAMHIL_EXIT_USAGE;
		if (r > 0)
			continue;
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (strcmp(a, "--band") == 0) {
			if (pamhil_parse_number(argv[0], "--band M", v, 1e-4, 0.5, &band) < 0)
				return PAMHIL_EXIT_USAGE;
			i++;
		} else if (strcmp(a, "--lead") == 0) {
			if (pamhil_parse_number(argv[0], "--lead S", v, 0.0, 1.0, &lead) < 0)
				return PAMHIL_EXIT_USAGE;
			i++;
		} else if (strcmp(a, "--json") == 0) {
			json = true;
		} else if (strcmp(a, "--help") == 0) {
			usage(argv[0]);
			return PAMHIL_EXIT_OK;
		} else if (a[0] == '-' && a[1] == '-') {
			fprintf(stderr, "%s: unknown option %s\n", argv[0], a);
			return usage(argv[0]);
		} else if (!have_setpoint) {
			if (pamhil_parse_number(argv[0], "SETPOINT_M", a, 0.0, SETPOINT_MAX_M, &setpoint) < 0)
				return PAMHIL_EXIT_USAGE;
			have_setpoint = true;
		} else {
			fprintf(stderr, "%s: unexpected argument '%s'\n", argv[0], a);
			return usage(argv[0]);
		}
	}
	if (!have_setpoint) {
		fprintf(stderr, "%s: missing SETPOINT_M (arm position, in [0, %g] m)\n", argv[0],
			SETPOINT_MAX_M);
		return usage(argv[0]);
	}
	struct bangbang_run run;
	run.track = malloc(sizeof *run.track);
	if (run.track == NULL) {
		fprintf(stderr, "%s: out of memory\n", argv[0]);
		return PAMHIL_EXIT_NO_SERVER;
	}
	bangbang_init(&run.law, setpoint, band, lead);
	pamhil_track_init(run.track, setpoint, band);
	struct pamhil_controller ctl = {.ctx = &run, .control = control, .observe = observe};
	struct pamhil_client_result res;
	int rc = pamhil_client_run(&opts, &ctl, &res);
	if (rc == PAMHIL_EXIT_OK) {
		struct pamhil_track_summary s;
		pamhil_track_summarize(run.track, 1.0, &s);
		pamhil_track_print(stdout, "bangbang", run.track, &s, &res, json);
		if (!json)
			printf("  valve switches         %llu\n", (unsigned long long)run.law.switches);
	}
	free(run.track);
	return rc;
}
