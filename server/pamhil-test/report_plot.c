/* report_plot.c - a case's plot (report.h): the settle and value
 * expectations' signals (default arm_position_m) and the reference over
 * plant time, each settle band shaded from its `by`, a dashed line at each
 * fault's `at` labelled with its kind and a solid one at each trip (the
 * recording's safety_state going to tripped) labelled with its cause.
 *
 * Written as a gnuplot script and its data beside the PNG (NAME.gp,
 * NAME.dat: they re-plot by hand) and drawn by gnuplot, run with fork and
 * exec (no shell: a path is never a command). Long recordings are reduced
 * to each bucket's minimum and maximum, so that a spike still shows. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "expect.h"
#include "pam_safety.h"
#include "pamhil.h"
#include "pamhil_types.h"
#include "profile.h"
#include "report.h"

#define MAX_SIGNALS 8
#define MAX_TRIPS 64
#define BUCKETS 5000 /* a signal has at most 2 * BUCKETS points */

struct plot_sig {
	const char *name;
	int col;      /* a column; -1 for the reference */
	bool track;   /* tracking_error_m: reference - col */
	bool y2;      /* not a position: the right-hand axis */
};

struct plot {
	const struct test_case *c;
	const struct pamhil_rec_table *t;
	int tcol;
	size_t n_sig;
	struct plot_sig sig[MAX_SIGNALS + 1];
};

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err, errlen, fmt, ap);
	va_end(ap);
	return -1;
}

static double ref_at(const struct plot *p, double t)
{
	double v;
	return profile_eval(&p->c->reference, t, &v, NULL) ? v : NAN;
}

static double sig_at(const struct plot *p, const struct plot_sig *s, size_t r)
{
	double t = pamhil_rec_at(p->t, r, p->tcol);
	if (s->col < 0)
		return ref_at(p, t);
	double x = pamhil_rec_at(p->t, r, s->col);
	return s->track ? ref_at(p, t) - x : x;
}

static bool ends_with(const char *s, const char *tail)
{
	size_t a = strlen(s), b = strlen(tail);
	return a >= b && strcmp(s + a - b, tail) == 0;
}

static void add_signal(struct plot *p, const char *name)
{
	for (size_t i = 0; i < p->n_sig; i++)
		if (strcmp(p->sig[i].name, name) == 0)
			return;
	if (p->n_sig >= MAX_SIGNALS)
		return;
	struct plot_sig s = {.name = name, .col = pamhil_rec_column(p->t, name)};
	if (strcmp(name, "reference_position_m") == 0) {
		if (p->c->reference.n == 0)
			return;
		s.col = -1;
	} else if (strcmp(name, "tracking_error_m") == 0) {
		if (p->c->reference.n == 0)
			return;
		s.col = pamhil_rec_column(p->t, "arm_position_m");
		s.track = true;
	}
	if (s.col < 0 && strcmp(name, "reference_position_m") != 0)
		return; /* unknown: its expectation's verdict says so */
	s.y2 = !ends_with(name, "_m");
	p->sig[p->n_sig++] = s;
}

static void choose_signals(struct plot *p)
{
	for (size_t i = 0; i < p->c->n_expect; i++) {
		const struct expectation *e = &p->c->expect[i];
		if (e->kind == EXPECT_SETTLE || e->kind == EXPECT_VALUE)
			add_signal(p, e->signal != NULL && e->signal[0] ? e->signal : "arm_position_m");
	}
	if (p->n_sig == 0)
		add_signal(p, "arm_position_m");
	add_signal(p, "reference_position_m");
}

/* A gnuplot single-quoted string: '' stands for a quote. */
static void gp_str(FILE *f, const char *s)
{
	fputc('\'', f);
	for (; *s; s++) {
		if (*s == '\'')
			fputc('\'', f);
		fputc(*s, f);
	}
	fputc('\'', f);
}

static bool printable_path(const char *s)
{
	for (; *s; s++)
		if ((unsigned char)*s < 0x20)
			return false;
	return true;
}

/* One block per signal (gnuplot's `index`): "t value" lines, every row's
 * or each bucket's extremes in time order. */
static void write_data(FILE *f, const struct plot *p)
{
	size_t n = p->t->n_rows;
	size_t per = n > 2 * BUCKETS ? (n + BUCKETS - 1) / BUCKETS : 1;
	for (size_t k = 0; k < p->n_sig; k++) {
		const struct plot_sig *s = &p->sig[k];
		fprintf(f, "# %s\n", s->name);
		for (size_t b = 0; b < n; b += per) {
			size_t e = b + per < n ? b + per : n, lo = b, hi = b;
			if (per == 1) {
				fprintf(f, "%.9g %.9g\n", pamhil_rec_at(p->t, b, p->tcol), sig_at(p, s, b));
				continue;
			}
			double lo_x = NAN, hi_x = NAN;
			for (size_t r = b; r < e; r++) {
				double x = sig_at(p, s, r);
				if (isnan(x))
					continue;
				if (isnan(lo_x) || x < lo_x) {
					lo = r;
					lo_x = x;
				}
				if (isnan(hi_x) || x > hi_x) {
					hi = r;
					hi_x = x;
				}
			}
			bool lo_first = lo <= hi;
			size_t a = lo_first ? lo : hi, z = lo_first ? hi : lo;
			fprintf(f, "%.9g %.9g\n", pamhil_rec_at(p->t, a, p->tcol), lo_first ? lo_x : hi_x);
			if (z != a)
				fprintf(f, "%.9g %.9g\n", pamhil_rec_at(p->t, z, p->tcol),
					lo_first ? hi_x : lo_x);
		}
		fputs("\n\n", f);
	}
}

/* A vertical line at t; its label up from the bottom (trips) or down from
 * the top (faults), so that a fault and the trip it causes a period later
 * do not write over each other. */
static void vline(FILE *f, double t, const char *color, const char *dash, const char *label,
		  bool top)
{
	fprintf(f, "set arrow from first %.9g, graph 0 to first %.9g, graph 1 nohead lc rgb '%s' %s lw 1.5 front\n",
		t, t, color, dash);
	fprintf(f, "set label ");
	gp_str(f, label);
	fprintf(f, " at first %.9g, graph %s rotate by 90 %s offset -0.8,0 tc rgb '%s' front\n", t,
		top ? "0.98" : "0.02", top ? "right" : "left", color);
}

static void write_marks(FILE *f, const struct plot *p, double t_end)
{
	int obj = 1;
	for (size_t i = 0; i < p->c->n_expect; i++) {
		const struct expectation *e = &p->c->expect[i];
		if (e->kind != EXPECT_SETTLE || !(e->tolerance >= 0.0))
			continue;
		double v = isnan(e->value) ? ref_at(p, t_end) : e->value;
		double by = isnan(e->by_s) ? pamhil_rec_at(p->t, 0, p->tcol) : e->by_s;
		if (isnan(v) || by > t_end)
			continue;
		fprintf(f, "set object %d rect from first %.9g, first %.9g to first %.9g, first %.9g "
			   "fc rgb '#2ca02c' fs solid 0.15 noborder behind\n",
			obj++, by, v - e->tolerance, t_end, v + e->tolerance);
	}
	for (size_t i = 0; i < p->c->n_faults; i++)
		vline(f, p->c->faults[i].at_s, "#ff7f0e", "dt 2",
		      expect_fault_kind_name(p->c->faults[i].kind), true);
	int scol = pamhil_rec_column(p->t, "safety_state");
	int ccol = pamhil_rec_column(p->t, "safety_cause");
	if (scol < 0)
		return;
	size_t trips = 0;
	for (size_t r = 0; r < p->t->n_rows && trips < MAX_TRIPS; r++) {
		bool now = pamhil_rec_at(p->t, r, scol) == pamhil_SAFETY_TRIPPED;
		bool before = r > 0 && pamhil_rec_at(p->t, r - 1, scol) == pamhil_SAFETY_TRIPPED;
		if (!now || before)
			continue;
		char label[64];
		double c = ccol >= 0 ? pamhil_rec_at(p->t, r, ccol) : NAN;
		snprintf(label, sizeof label, "trip: %s",
			 isnan(c) ? "?" : pamhil_cause_name((int32_t)c));
		vline(f, pamhil_rec_at(p->t, r, p->tcol), "#d62728", "dt 1", label, false);
		trips++;
	}
}

static void write_script(FILE *f, const struct plot *p, const struct case_result *r,
			 const char *png, const char *dat)
{
	double t0 = pamhil_rec_at(p->t, 0, p->tcol);
	double t_end = pamhil_rec_at(p->t, p->t->n_rows - 1, p->tcol);
	bool y2 = false;
	for (size_t k = 0; k < p->n_sig; k++)
		y2 |= p->sig[k].y2;
	fputs("# pamhil-test: a case's plot (gnuplot NAME.gp re-draws it)\n"
	      "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
	      "  set terminal pngcairo size 1280,720 noenhanced font ',10'\n"
	      "} else {\n"
	      "  set terminal png size 1280,720 noenhanced\n"
	      "}\n", f);
	fputs("set output ", f);
	gp_str(f, png);
	char title[400];
	snprintf(title, sizeof title, "%s/%s: %s", r->suite, r->name, verdict_status_name(r->status));
	fputs("\nset title ", f);
	gp_str(f, title);
	fputs("\nset xlabel 'plant time [s]'\nset ylabel 'position [m]'\n"
	      "set grid\nset key below\n", f);
	if (y2)
		fputs("set ytics nomirror\nset y2tics\nset y2label 'other signals'\n", f);
	if (t_end > t0)
		fprintf(f, "set xrange [%.9g:%.9g]\n", t0, t_end);
	write_marks(f, p, t_end);
	fputs("plot ", f);
	for (size_t k = 0; k < p->n_sig; k++) {
		const struct plot_sig *s = &p->sig[k];
		if (k > 0)
			fputs(", \\\n     ", f);
		gp_str(f, dat);
		fprintf(f, " index %zu using 1:2 with lines lw %s axes x1%s title ", k,
			s->col < 0 ? "1.5 dt 3" : "1.2", s->y2 ? "y2" : "y1");
		gp_str(f, s->name);
	}
	fputs("\n", f);
}

/* gnuplot SCRIPT, its stderr kept for the message. */
static int run_gnuplot(const char *script, char *err, size_t errlen)
{
	int pfd[2];
	if (pipe2(pfd, O_CLOEXEC) != 0)
		return fail(err, errlen, "pipe: %s", strerror(errno));
	pid_t pid = fork();
	if (pid < 0) {
		close(pfd[0]);
		close(pfd[1]);
		return fail(err, errlen, "fork: %s", strerror(errno));
	}
	if (pid == 0) {
		int devnull = open("/dev/null", O_RDWR);
		if (devnull >= 0) {
			dup2(devnull, STDIN_FILENO);
			dup2(devnull, STDOUT_FILENO);
		}
		dup2(pfd[1], STDERR_FILENO);
		char *const argv[] = {"gnuplot", (char *)script, NULL};
		execvp("gnuplot", argv);
		dprintf(STDERR_FILENO, "cannot run gnuplot (the package gnuplot-nox): %s\n",
			strerror(errno));
		_exit(127);
	}
	close(pfd[1]);
	char msg[512];
	size_t used = 0;
	for (;;) {
		char buf[4096];
		ssize_t got = read(pfd[0], buf, sizeof buf);
		if (got < 0 && errno == EINTR)
			continue;
		if (got <= 0)
			break;
		size_t take = (size_t)got < sizeof msg - 1 - used ? (size_t)got : sizeof msg - 1 - used;
		memcpy(msg + used, buf, take);
		used += take;
	}
	msg[used] = '\0';
	close(pfd[0]);
	int status;
	while (waitpid(pid, &status, 0) < 0)
		if (errno != EINTR)
			return fail(err, errlen, "waitpid: %s", strerror(errno));
	if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
		return 0;
	/* the message's last non-empty line: gnuplot says what went wrong there */
	while (used > 0 && (msg[used - 1] == '\n' || msg[used - 1] == ' '))
		msg[--used] = '\0';
	char *line = strrchr(msg, '\n');
	line = line ? line + 1 : msg;
	if (WIFEXITED(status))
		return fail(err, errlen, "gnuplot %s: exit %d: %s", script, WEXITSTATUS(status),
			    line[0] ? line : "(no message)");
	return fail(err, errlen, "gnuplot %s: killed by signal %d", script, WTERMSIG(status));
}

int report_plot(const struct test_case *c, const struct case_result *r, const struct pamhil_rec_table *t,
		const char *png_path, char *err, size_t errlen)
{
	if (t == NULL || t->n_rows == 0)
		return fail(err, errlen, "%s: no recording to plot", png_path);
	struct plot p = {.c = c, .t = t, .tcol = pamhil_rec_column(t, "t_s")};
	if (p.tcol < 0)
		return fail(err, errlen, "%s: the recording has no t_s column", png_path);
	if (!printable_path(png_path))
		return fail(err, errlen, "%s: a control character in the path", png_path);
	choose_signals(&p);
	if (p.n_sig == 0)
		return fail(err, errlen, "%s: nothing to plot (no arm_position_m, no reference)",
			    png_path);
	char base[4096], script[4200], dat[4200];
	size_t len = strlen(png_path);
	if (len >= sizeof base)
		return fail(err, errlen, "%s: path too long", png_path);
	memcpy(base, png_path, len + 1);
	if (ends_with(base, ".png"))
		base[len - 4] = '\0';
	snprintf(script, sizeof script, "%s.gp", base);
	snprintf(dat, sizeof dat, "%s.dat", base);

	FILE *f = fopen(dat, "w");
	if (f == NULL)
		return fail(err, errlen, "%s: cannot write: %s", dat, strerror(errno));
	write_data(f, &p);
	if (fclose(f) != 0)
		return fail(err, errlen, "%s: cannot write: %s", dat, strerror(errno));
	f = fopen(script, "w");
	if (f == NULL)
		return fail(err, errlen, "%s: cannot write: %s", script, strerror(errno));
	write_script(f, &p, r, png_path, dat);
	if (fclose(f) != 0)
		return fail(err, errlen, "%s: cannot write: %s", script, strerror(errno));

	remove(png_path);
	if (run_gnuplot(script, err, errlen) != 0)
		return -1;
	struct stat st;
	if (stat(png_path, &st) != 0 || st.st_size == 0)
		return fail(err, errlen, "%s: gnuplot wrote no image", png_path);
	return 0;
}
