/* bench_recorder.c - the recorder's own CPU per period, CSV against MCAP, on
 * the periods of a real recording (a benchmark: it asserts nothing).
 *
 * Reads a pamhild CSV recording (idl/pamhil_recording.h columns) into
 * memory, then writes those periods again, each way --repeat times, and
 * takes the fastest pass (the host's noise only ever adds): as pamhild's
 * publisher does it, the CSV row with the server's columns
 * (pamhil_recording_write_row into a 1 MiB-buffered FILE), and the MCAP
 * PlantState message (pamhil_mcap_write: JSON, zstd chunks, indexes), plus
 * the JSON encoding alone, and the black box's copy of the PlantState into
 * its ring (blackbox_put, 10 s before and 5 s after). CPU time of this
 * process (CLOCK_PROCESS_CPUTIME_ID) per period, and bytes per period.
 * tests/bench/bench_mcap.py runs it.
 *
 * usage: bench_recorder FILE.csv [--repeat N] [--out DIR]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "blackbox.h"
#include "pamhil_json.h"
#include "pamhil_mcap.h"
#include "pamhil_recording.h"

static double cpu_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
	return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static void set_cell(struct pamhil_recording_row *r, const struct pamhil_recording_column *c, const char *v)
{
	char *p = (char *)r + c->offset;
	switch (c->type) {
	case PAMHIL_REC_U64: *(uint64_t *)p = strtoull(v, NULL, 10); break;
	case PAMHIL_REC_I64: *(int64_t *)p = strtoll(v, NULL, 10); break;
	case PAMHIL_REC_I32: *(int32_t *)p = (int32_t)strtol(v, NULL, 10); break;
	case PAMHIL_REC_U32: *(uint32_t *)p = (uint32_t)strtoul(v, NULL, 10); break;
	case PAMHIL_REC_BOOL: *(bool *)p = strtol(v, NULL, 10) != 0; break;
	case PAMHIL_REC_F64: *(double *)p = strtod(v, NULL); break;
	}
}

/* the rows of a recording; *n set */
static struct pamhil_recording_row *read_csv(const char *path, size_t *n)
{
	FILE *f = fopen(path, "r");
	if (f == NULL) {
		perror(path);
		exit(1);
	}
	static char line[8192];
	const struct pamhil_recording_column *cols[64] = {0};
	size_t ncols = 0, cap = 1 << 16;
	struct pamhil_recording_row *rows = calloc(cap, sizeof *rows);
	if (fgets(line, sizeof line, f) == NULL)
		exit(1);
	for (char *tok = strtok(line, ",\n"); tok != NULL && ncols < 64; tok = strtok(NULL, ",\n"), ncols++)
		for (size_t i = 0; i < pamhil_recording_column_count; i++)
			if (strcmp(pamhil_recording_columns[i].name, tok) == 0)
				cols[ncols] = &pamhil_recording_columns[i];
	*n = 0;
	while (fgets(line, sizeof line, f) != NULL) {
		if (*n == cap)
			rows = realloc(rows, (cap *= 2) * sizeof *rows);
		struct pamhil_recording_row *r = &rows[(*n)++];
		memset(r, 0, sizeof *r);
		r->have_server_columns = true;
		r->state.rig_id = 1;
		char *s = line;
		for (size_t k = 0; k < ncols; k++) {
			char *end = strpbrk(s, ",\n");
			if (end != NULL)
				*end = '\0';
			if (cols[k] != NULL && *s != '\0')
				set_cell(r, cols[k], s);
			s = end ? end + 1 : s + strlen(s);
		}
	}
	fclose(f);
	return rows;
}

static long file_size(const char *path)
{
	struct stat st;
	return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		fprintf(stderr, "usage: bench_recorder FILE.csv [--repeat N] [--out DIR]\n");
		return 2;
	}
	int repeat = 5;
	const char *dir = "/tmp";
	for (int i = 2; i + 1 < argc; i += 2) {
		if (strcmp(argv[i], "--repeat") == 0)
			repeat = atoi(argv[i + 1]);
		else if (strcmp(argv[i], "--out") == 0)
			dir = argv[i + 1];
	}
	size_t n;
	struct pamhil_recording_row *rows = read_csv(argv[1], &n);
	char csv[4096], mcap[4096], msg[512];
	snprintf(csv, sizeof csv, "%s/bench-recorder.csv", dir);
	snprintf(mcap, sizeof mcap, "%s/bench-recorder.mcap", dir);
	double best_csv = 1e9, best_mcap = 1e9, best_json = 1e9, best_bb = 1e9;
	struct blackbox_config bc = {.before_s = 10, .after_s = 5, .status_hz = 10,
				     .rate_hz = n > 1 ? 1e9 / ((double)(rows[n - 1].state.t_mono_ns - rows[0].state.t_mono_ns) / (double)(n - 1)) : 1000};
	snprintf(bc.dir, sizeof bc.dir, "%s", dir);
	if (bc.rate_hz < 100 || bc.rate_hz > 20000)
		bc.rate_hz = 10000; /* lockstep: no wall-clock rate */
	struct blackbox *bb = blackbox_create(&bc, msg, sizeof msg);
	if (bb == NULL) {
		fprintf(stderr, "%s\n", msg);
		return 1;
	}
	static char json[PAMHIL_JSON_MESSAGE_MAX];
	size_t json_bytes = 0;
	for (int k = 0; k < repeat; k++) {
		double t0 = cpu_s();
		FILE *f = fopen(csv, "w");
		static char buf[1 << 20];
		setvbuf(f, buf, _IOFBF, sizeof buf);
		pamhil_recording_write_header(f);
		for (size_t i = 0; i < n; i++)
			pamhil_recording_write_row(f, &rows[i]);
		fclose(f);
		double t1 = cpu_s();
		struct pamhil_mcap_options o = {.library = "bench_recorder"};
		struct pamhil_mcap *m = pamhil_mcap_open(mcap, &o, msg, sizeof msg);
		if (m == NULL) {
			fprintf(stderr, "%s\n", msg);
			return 1;
		}
		for (size_t i = 0; i < n; i++)
			pamhil_mcap_write(m, PAMHIL_MCAP_PLANT_STATE, &rows[i].state, rows[i].state.t_mono_ns,
					  rows[i].state.t_mono_ns);
		if (pamhil_mcap_close(m, msg, sizeof msg) != 0) {
			fprintf(stderr, "%s\n", msg);
			return 1;
		}
		double t2 = cpu_s();
		json_bytes = 0;
		for (size_t i = 0; i < n; i++)
			json_bytes += pamhil_json_encode(&pamhil_type_PlantState, &rows[i].state, json, sizeof json);
		double t3 = cpu_s();
		for (size_t i = 0; i < n; i++)
			blackbox_put(bb, PAMHIL_MCAP_PLANT_STATE, &rows[i].state, rows[i].state.t_mono_ns,
				     rows[i].state.t_mono_ns);
		double t4 = cpu_s();
		if (t4 - t3 < best_bb)
			best_bb = t4 - t3;
		if (t1 - t0 < best_csv)
			best_csv = t1 - t0;
		if (t2 - t1 < best_mcap)
			best_mcap = t2 - t1;
		if (t3 - t2 < best_json)
			best_json = t3 - t2;
	}
	printf("{\"periods\": %zu, \"csv_ns_per_period\": %.1f, \"mcap_ns_per_period\": %.1f, "
	       "\"json_ns_per_period\": %.1f, \"blackbox_put_ns_per_period\": %.1f, "
	       "\"csv_bytes_per_period\": %.1f, \"mcap_bytes_per_period\": %.1f, "
	       "\"json_bytes_per_period\": %.1f}\n",
	       n, best_csv / (double)n * 1e9, best_mcap / (double)n * 1e9, best_json / (double)n * 1e9,
	       best_bb / (double)n * 1e9,
	       (double)file_size(csv) / (double)n, (double)file_size(mcap) / (double)n,
	       (double)json_bytes / (double)n);
	blackbox_destroy(bb);
	remove(csv);
	remove(mcap);
	free(rows);
	return 0;
}
