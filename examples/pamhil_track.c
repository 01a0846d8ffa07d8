/* pamhil_track.c - error statistics of an example run (pamhil_track.h). */
#include <math.h>

#include "pamhil_track.h"

void pamhil_track_init(struct pamhil_track *t, double setpoint_m, double tol_m)
{
	t->setpoint_m = setpoint_m;
	t->tol_m = tol_m;
	t->started = false;
	t->reach_time_s = NAN;
	t->head = t->count = 0;
	t->last_t_s = t->last_x_m = NAN;
	t->last_target_m = setpoint_m;
	t->reference_samples = 0;
}

void pamhil_track_add(struct pamhil_track *t, double t_s, double x_m)
{
	pamhil_track_add_ref(t, t_s, x_m, NULL);
}

void pamhil_track_add_ref(struct pamhil_track *t, double t_s, double x_m,
			  const pamhil_Reference *ref)
{
	double target = ref != NULL ? ref->position_m : t->setpoint_m;
	if (ref != NULL)
		t->reference_samples++;
	if (!t->started) {
		t->started = true;
		t->t0_s = t_s;
		t->x0_m = x_m;
		t->x_min_m = t->x_max_m = x_m;
	}
	double e = target - x_m;
	if (isnan(t->reach_time_s) && fabs(e) <= t->tol_m)
		t->reach_time_s = t_s - t->t0_s;
	if (x_m < t->x_min_m)
		t->x_min_m = x_m;
	if (x_m > t->x_max_m)
		t->x_max_m = x_m;
	size_t at = (t->head + t->count) % PAMHIL_TRACK_CAPACITY;
	if (t->count == PAMHIL_TRACK_CAPACITY)
		t->head = (t->head + 1) % PAMHIL_TRACK_CAPACITY; /* overwrite the oldest */
	else
		t->count++;
	t->t_s[at] = t_s;
	t->e_m[at] = e;
	t->last_t_s = t_s;
	t->last_x_m = x_m;
	t->last_target_m = target;
}

void pamhil_track_summarize(const struct pamhil_track *t, double window_s,
			    struct pamhil_track_summary *out)
{
	double target = t->last_target_m;
	out->final_position_m = t->last_x_m;
	out->final_target_m = target;
	out->final_error_m = target - t->last_x_m;
	out->reach_time_s = t->reach_time_s;
	out->run_time_s = t->started ? t->last_t_s - t->t0_s : 0.0;
	out->overshoot_m = 0.0;
	if (t->started)
		out->overshoot_m = t->x0_m < target ? fmax(0.0, t->x_max_m - target)
						    : fmax(0.0, target - t->x_min_m);
	double sum2 = 0.0, worst = 0.0;
	size_t n = 0;
	for (size_t k = 0; k < t->count; k++) {
		size_t i = (t->head + k) % PAMHIL_TRACK_CAPACITY;
		if (t->t_s[i] < t->last_t_s - window_s)
			continue;
		sum2 += t->e_m[i] * t->e_m[i];
		worst = fmax(worst, fabs(t->e_m[i]));
		n++;
	}
	out->window_samples = n;
	out->rms_error_window_m = n > 0 ? sqrt(sum2 / (double)n) : NAN;
	out->max_abs_error_window_m = n > 0 ? worst : NAN;
}

static const char *mode_name(int32_t m)
{
	return m == pamhil_MODE_SIM ? "sim" : m == pamhil_MODE_LOCKSTEP ? "lockstep" : "rig";
}

static void json_number(FILE *f, const char *key, double v, bool comma)
{
	if (isfinite(v))
		fprintf(f, "\"%s\":%.9g%s", key, v, comma ? "," : "");
	else
		fprintf(f, "\"%s\":null%s", key, comma ? "," : "");
}

/* the control loop's wall time and, in lockstep, its step round trips */
static void print_loop_timing_json(FILE *f, const struct pamhil_client_result *r)
{
	json_number(f, "loop_wall_s", r->loop_wall_s, true);
	json_number(f, "real_time_factor", r->loop_wall_s > 0 ? r->loop_plant_s / r->loop_wall_s : NAN, true);
	fprintf(f, "\"step_rtt_n\":%llu,", (unsigned long long)r->step_rtt.n);
	json_number(f, "step_rtt_mean_us", r->step_rtt.mean_us, true);
	json_number(f, "step_rtt_p50_us", r->step_rtt.p50_us, true);
	json_number(f, "step_rtt_p99_us", r->step_rtt.p99_us, true);
	json_number(f, "step_rtt_max_us", r->step_rtt.max_us, true);
}

void pamhil_track_print(FILE *f, const char *controller, const struct pamhil_track *t,
			const struct pamhil_track_summary *s, const struct pamhil_client_result *r,
			bool json)
{
	if (json) {
		fprintf(f, "{\"controller\":\"%s\",\"mode\":\"%s\",", controller,
			mode_name(r->server_mode));
		json_number(f, "server_rate_hz", r->server_rate_hz, true);
		json_number(f, "setpoint_m", t->setpoint_m, true);
		fprintf(f, "\"reference\":%s,\"reference_states\":%zu,",
			t->reference_samples > 0 ? "true" : "false", t->reference_samples);
		json_number(f, "final_target_m", s->final_target_m, true);
		json_number(f, "final_position_m", s->final_position_m, true);
		json_number(f, "final_error_m", s->final_error_m, true);
		json_number(f, "rms_error_last_1s_m", s->rms_error_window_m, true);
		json_number(f, "max_abs_error_last_1s_m", s->max_abs_error_window_m, true);
		json_number(f, "reach_time_s", s->reach_time_s, true);
		json_number(f, "overshoot_m", s->overshoot_m, true);
		json_number(f, "run_time_s", s->run_time_s, true);
		print_loop_timing_json(f, r);
		fprintf(f, "\"commands_sent\":%llu,\"steps\":%llu,\"states\":%llu,"
			   "\"states_missing\":%llu,\"tripped_states\":%llu}\n",
			(unsigned long long)r->commands_sent, (unsigned long long)r->steps,
			(unsigned long long)r->states, (unsigned long long)r->states_missing,
			(unsigned long long)r->tripped_states);
		fflush(f);
		return;
	}
	fprintf(f, "%s on pamhild (%s, %.0f Hz): set point %.4f m, %.2f s of plant time\n",
		controller, mode_name(r->server_mode), r->server_rate_hz, t->setpoint_m,
		s->run_time_s);
	if (t->reference_samples > 0)
		fprintf(f, "  following the server's Reference in %zu states (final set point %.4f m)\n",
			t->reference_samples, s->final_target_m);
	fprintf(f, "  final position         %.4f m (error %+.4f m)\n", s->final_position_m,
		s->final_error_m);
	fprintf(f, "  RMS error, last 1 s    %.4f m (worst %.4f m, %zu states)\n",
		s->rms_error_window_m, s->max_abs_error_window_m, s->window_samples);
	if (isnan(s->reach_time_s))
		fprintf(f, "  within %.3f m          never\n", t->tol_m);
	else
		fprintf(f, "  within %.3f m          after %.3f s\n", t->tol_m, s->reach_time_s);
	fprintf(f, "  overshoot              %.4f m\n", s->overshoot_m);
	fprintf(f, "  commands sent          %llu (%llu steps, %llu states, %llu missing)\n",
		(unsigned long long)r->commands_sent, (unsigned long long)r->steps,
		(unsigned long long)r->states, (unsigned long long)r->states_missing);
	if (r->step_rtt.n > 0)
		fprintf(f, "  lockstep               %.2f s wall, %.1fx real time; step round trip p50 %.0f us, "
			   "p99 %.0f us\n", r->loop_wall_s, r->loop_plant_s / r->loop_wall_s, r->step_rtt.p50_us,
			r->step_rtt.p99_us);
	if (r->tripped_states > 0)
		fprintf(f, "  WARNING: the safety layer was tripped in %llu states\n",
			(unsigned long long)r->tripped_states);
}
