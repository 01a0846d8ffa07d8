/* bench_rec_table.c - how long rec_table_read takes for a recording of
 * ROWS periods written by pamhild's own writer (every column, doubles of
 * 17 digits as a plant gives them). Measures, asserts nothing.
 *
 *     bench_rec_table [ROWS] [PATH]     (default 1000000, /tmp/bench_rec_table.csv)
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "pamhil_recording.h"
#include "rec_table.h"

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
	size_t rows = argc > 1 ? strtoull(argv[1], NULL, 10) : 1000000;
	const char *path = argc > 2 ? argv[2] : "/tmp/bench_rec_table.csv";
	FILE *f = fopen(path, "w");
	if (f == NULL) {
		perror(path);
		return 1;
	}
	pamhil_recording_write_header(f);
	struct pamhil_recording_row r;
	memset(&r, 0, sizeof r);
	r.have_server_columns = true;
	for (size_t i = 0; i < rows; i++) {
		double t = (double)(i + 1) * 1e-3;
		r.state.seq = i + 1;
		r.state.t_sim_s = t;
		r.state.t_mono_ns = 1700000000000000000LL + (long long)i * 1000000;
		r.state.x_m = 0.1 + 0.05 * sin(t);
		r.state.v_m_s = 0.05 * cos(t);
		r.state.a_m_s2 = -0.05 * sin(t);
		r.state.pressure_MPa_gauge = 0.3 + 0.01 * sin(3 * t);
		r.state.force_N = 800.0 + 10 * cos(2 * t);
		r.state.arm_position_m = 8.0 * r.state.x_m;
		r.state.arm_velocity_m_s = 8.0 * r.state.v_m_s;
		r.state.arm_accel_m_s2 = 8.0 * r.state.a_m_s2;
		r.true_x_m = r.state.x_m;
		r.true_pressure_MPa_gauge = r.state.pressure_MPa_gauge;
		r.state.load_kg = 30.0;
		r.state.valve_mode = 3;
		r.state.valve_u = 0.3 * sin(7 * t);
		r.state.last_valve_seq = UINT64_C(1797468681197821412) + i; /* a random base */
		r.state.last_operator_seq = 0;
		pamhil_recording_write_row(f, &r);
	}
	long bytes = ftell(f);
	fclose(f);
	struct pamhil_rec_table tab;
	char err[256];
	double t0 = now_s();
	if (rec_table_read(path, &tab, err, sizeof err) != 0) {
		fprintf(stderr, "%s\n", err);
		return 1;
	}
	double dt = now_s() - t0;
	printf("rec_table_read: %zu rows x %zu columns (%.0f MB) in %.3f s: %.0f ns a cell\n",
	       tab.n_rows, tab.n_cols, bytes / 1e6, dt, dt / (double)(tab.n_rows * tab.n_cols) * 1e9);
	pamhil_rec_free(&tab);
	if (argc <= 2)
		unlink(path);
	return 0;
}
