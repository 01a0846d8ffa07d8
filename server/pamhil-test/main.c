/* main.c - `pamhil-test`: run controller test cases (docs/testing.md).
 *
 *   pamhil-test run FILE... [-j N] [--shard K/N] [--junit F] [--json F] [--out DIR]
 *                   [--plot] [--domain-base D] [--pamhild PATH] [--list] [--verbose]
 *   pamhil-test merge [--junit F] [--json F] REPORT.json...
 *   pamhil-test check FILE...
 *
 * Each case runs in a worker process of its own (forked before this
 * process touches DDS), on DDS domain domain-base + its worker slot. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "pamhil_security.h"
#include "case_file.h"
#include "report.h"
#include "run_case.h"

#define EXIT_PASS 0
#define EXIT_FAILED 1
#define EXIT_ERROR 2
#define JOBS_MAX 64
#define DOMAIN_MAX 232

struct cli {
	const char *verb;
	const char **files;
	size_t n_files;
	unsigned jobs, shard_k, shard_n;
	const char *junit, *json;
	bool list;
	struct runner_opts run;
	char pamhild_buf[PATH_MAX];
};

static int usage(FILE *f)
{
	fputs("usage: pamhil-test run FILE... [-j N] [--shard K/N] [--junit F] [--json F] [--out DIR]\n"
	      "                       [--plot] [--domain-base D] [--pamhild PATH] [--list] [--verbose]\n"
	      "                       [--security DIR/NAME] [--server-security DIR/NAME]\n"
	      "                       [--controller-security DIR/NAME]   (DDS Security, docs/testing.md)\n"
	      "       pamhil-test merge [--junit F] [--json F] REPORT.json...\n"
	      "       pamhil-test check FILE...\n"
	      "exit: 0 every case passed, 1 a case failed, 2 an error of a file, the command line or the set-up\n"
	      "case files: docs/testing.md\n",
	      f);
	return EXIT_ERROR;
}

static double now_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int parse_uint(const char *opt, const char *v, unsigned lo, unsigned hi, unsigned *out)
{
	char *end = NULL;
	errno = 0;
	unsigned long x = v ? strtoul(v, &end, 10) : 0;
	if (v == NULL || end == v || *end != '\0' || errno != 0 || x < lo || x > hi) {
		fprintf(stderr, "pamhil-test: %s needs an integer in [%u, %u]\n", opt, lo, hi);
		return -1;
	}
	*out = (unsigned)x;
	return 0;
}

static int parse_shard(const char *v, unsigned *k, unsigned *n)
{
	unsigned a, b;
	char tail;
	if (v == NULL || sscanf(v, "%u/%u%c", &a, &b, &tail) != 2 || b < 1 || b > 100000 || a < 1 || a > b) {
		fprintf(stderr, "pamhil-test: --shard needs K/N with 1 <= K <= N (e.g. 2/3)\n");
		return -1;
	}
	*k = a;
	*n = b;
	return 0;
}

/* The directory of this program's binary (the build tree's
 * server/pamhil-test, or an install's bin), "" if unknown. */
static void self_dir(char *buf, size_t len)
{
	buf[0] = '\0';
	ssize_t n = readlink("/proc/self/exe", buf, len - 1);
	if (n <= 0) {
		buf[0] = '\0';
		return;
	}
	buf[n] = '\0';
	char *slash = strrchr(buf, '/');
	if (slash != NULL)
		*slash = '\0';
	else
		buf[0] = '\0';
}

/* pamhild: --pamhild, $PAMHIL_PAMHILD, the build tree beside this binary, $PATH. */
static const char *find_pamhild(struct cli *c)
{
	const char *env = getenv("PAMHIL_PAMHILD");
	if (env != NULL && *env)
		return env;
	char self[PATH_MAX - 64];
	self_dir(self, sizeof self);
	if (self[0]) {
		snprintf(c->pamhild_buf, sizeof c->pamhild_buf, "%s/../pamhild/pamhild", self);
		if (access(c->pamhild_buf, X_OK) == 0)
			return c->pamhild_buf;
		snprintf(c->pamhild_buf, sizeof c->pamhild_buf, "%s/pamhild", self);
		if (access(c->pamhild_buf, X_OK) == 0)
			return c->pamhild_buf;
	}
	const char *path = getenv("PATH");
	while (path != NULL && *path) {
		const char *colon = strchr(path, ':');
		size_t len = colon ? (size_t)(colon - path) : strlen(path);
		snprintf(c->pamhild_buf, sizeof c->pamhild_buf, "%.*s/pamhild", (int)len, path);
		if (access(c->pamhild_buf, X_OK) == 0)
			return c->pamhild_buf;
		path = colon ? colon + 1 : NULL;
	}
	return NULL;
}

/* the identities of --security, --server-security, --controller-security
 * checked before any case: one line naming the file and the reason */
static int check_security(const struct runner_opts *o)
{
	const char *ids[] = {o->security, o->server_security, o->controller_security};
	for (size_t i = 0; i < sizeof ids / sizeof ids[0]; i++) {
		struct pamhil_security sec;
		char msg[PAMHIL_SECURITY_MSG_MAX];
		if (ids[i] != NULL && pamhil_security_load(&sec, ids[i], 0, msg, sizeof msg) != 0) {
			fprintf(stderr, "pamhil-test: %s\n", msg);
			return -1;
		}
	}
	return 0;
}

static int parse_cli(int argc, char **argv, struct cli *c)
{
	*c = (struct cli){.jobs = 1, .shard_k = 1, .shard_n = 1,
			  .run = {.out_dir = "pamhil-test-out", .domain_base = 100}};
	if (argc < 2)
		return usage(stderr), -1;
	c->verb = argv[1];
	if (strcmp(c->verb, "--help") == 0 || strcmp(c->verb, "-h") == 0) {
		usage(stdout);
		exit(EXIT_PASS);
	}
	if (strcmp(c->verb, "run") && strcmp(c->verb, "merge") && strcmp(c->verb, "check")) {
		fprintf(stderr, "pamhil-test: unknown command '%s'\n", c->verb);
		return usage(stderr), -1;
	}
	c->files = calloc((size_t)argc, sizeof *c->files);
	if (c->files == NULL)
		return -1;
	for (int i = 2; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		bool run = strcmp(c->verb, "run") == 0, out = run || strcmp(c->verb, "merge") == 0;
		int rc = 1;
		if (run && strcmp(a, "-j") == 0)
			rc = parse_uint("-j", v, 1, JOBS_MAX, &c->jobs);
		else if (run && strcmp(a, "--shard") == 0)
			rc = parse_shard(v, &c->shard_k, &c->shard_n);
		else if (run && strcmp(a, "--domain-base") == 0)
			rc = parse_uint("--domain-base", v, 0, DOMAIN_MAX, &c->run.domain_base);
		else if (out && (strcmp(a, "--junit") == 0 || strcmp(a, "--json") == 0 ||
				 (run && (strcmp(a, "--out") == 0 || strcmp(a, "--pamhild") == 0 ||
					  strcmp(a, "--security") == 0 || strcmp(a, "--server-security") == 0 ||
					  strcmp(a, "--controller-security") == 0)))) {
			if (v == NULL) {
				fprintf(stderr, "pamhil-test: %s needs a path\n", a);
				return -1;
			}
			const char **dst = strcmp(a, "--junit") == 0 ? &c->junit
					   : strcmp(a, "--json") == 0 ? &c->json
					   : strcmp(a, "--out") == 0  ? &c->run.out_dir
					   : strcmp(a, "--security") == 0 ? &c->run.security
					   : strcmp(a, "--server-security") == 0 ? &c->run.server_security
					   : strcmp(a, "--controller-security") == 0 ? &c->run.controller_security
								      : &c->run.pamhild;
			*dst = v;
			rc = 0;
		} else if (run && strcmp(a, "--plot") == 0) {
			c->run.plot = true;
			rc = 2;
		} else if (run && strcmp(a, "--list") == 0) {
			c->list = true;
			rc = 2;
		} else if (run && strcmp(a, "--verbose") == 0) {
			c->run.verbose = true;
			rc = 2;
		} else if (a[0] == '-' && a[1] != '\0') {
			fprintf(stderr, "pamhil-test %s: unknown option %s\n", c->verb, a);
			return usage(stderr), -1;
		} else {
			c->files[c->n_files++] = a;
			rc = 2;
		}
		if (rc < 0)
			return -1;
		if (rc == 0)
			i++;
	}
	if (c->n_files == 0) {
		fprintf(stderr, "pamhil-test %s: no %s given\n", c->verb,
			strcmp(c->verb, "merge") == 0 ? "report" : "case file");
		return usage(stderr), -1;
	}
	if (check_security(&c->run) != 0)
		return -1;
	if (c->run.domain_base + c->jobs - 1 > DOMAIN_MAX) {
		fprintf(stderr, "pamhil-test: --domain-base %u with -j %u goes beyond DDS domain %u\n",
			c->run.domain_base, c->jobs, DOMAIN_MAX);
		return -1;
	}
	return 0;
}

static int cmp_result(const void *a, const void *b)
{
	const struct case_result *x = a, *y = b;
	int s = strcmp(x->suite, y->suite);
	return s ? s : strcmp(x->name, y->name);
}

static int write_reports(const struct cli *c, struct case_result *r, size_t n, double wall_s)
{
	char err[600];
	qsort(r, n, sizeof *r, cmp_result);
	if (c->json != NULL && report_write_json(c->json, r, n, wall_s, err, sizeof err) < 0) {
		fprintf(stderr, "pamhil-test: %s\n", err);
		return -1;
	}
	if (c->junit != NULL && report_write_junit(c->junit, r, n, err, sizeof err) < 0) {
		fprintf(stderr, "pamhil-test: %s\n", err);
		return -1;
	}
	return 0;
}

static void print_result(const struct case_result *r)
{
	static const char *word[] = {[VERDICT_PASS] = "PASS ", [VERDICT_FAIL] = "FAIL ",
				     [VERDICT_ERROR] = "ERROR"};
	double factor = r->wall_s > 0 ? r->plant_s / r->wall_s : 0;
	printf("%s %s/%s  %.3g s plant in %.3g s wall (%.1fx)\n", word[r->status], r->suite, r->name,
	       r->plant_s, r->wall_s, factor);
	if (r->status == VERDICT_ERROR && r->error[0])
		printf("      error: %s\n", r->error);
	for (size_t i = 0; i < r->n_verdicts; i++)
		if (r->verdicts[i].status != VERDICT_PASS)
			printf("      %s %s: %s\n", verdict_status_name(r->verdicts[i].status),
			       r->verdicts[i].name, r->verdicts[i].message);
	fflush(stdout);
}

/* A worker: one case, its result to verdicts.json; this process never
 * returns to main's loop. */
static void worker(const struct test_case *tc, const struct runner_opts *o, unsigned slot)
{
	struct case_result r;
	char dir[900], path[1024], err[600];
	run_case(tc, o, slot, &r);
	run_case_dir(tc, o, dir, sizeof dir);
	snprintf(path, sizeof path, "%s/verdicts.json", dir);
	int rc = report_write_case(path, &r, err, sizeof err);
	if (rc < 0)
		fprintf(stderr, "pamhil-test: %s\n", err);
	fflush(NULL);
	_exit(rc < 0 ? EXIT_ERROR : EXIT_PASS);
}

static void collect(const struct test_case *tc, const struct runner_opts *o, int status,
		    struct case_result *r)
{
	char dir[900], path[1024], err[600];
	run_case_dir(tc, o, dir, sizeof dir);
	snprintf(path, sizeof path, "%s/verdicts.json", dir);
	if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && report_read_case(path, r, err, sizeof err) == 0)
		return;
	run_case_result_init(tc, r);
	r->status = VERDICT_ERROR;
	if (WIFSIGNALED(status))
		snprintf(r->error, sizeof r->error, "the worker died of signal %d", WTERMSIG(status));
	else
		snprintf(r->error, sizeof r->error, "no result from the worker (%.400s)", err);
}

static int run_all(struct cli *c, struct test_case *cases, const size_t *idx, size_t n)
{
	struct case_result *res = calloc(n ? n : 1, sizeof *res);
	pid_t slot_pid[JOBS_MAX] = {0};
	size_t slot_case[JOBS_MAX] = {0};
	if (res == NULL)
		return EXIT_ERROR;
	double t0 = now_s();
	size_t next = 0, done = 0;
	fflush(NULL);
	while (done < n) {
		for (unsigned s = 0; s < c->jobs && next < n; s++) {
			if (slot_pid[s] != 0)
				continue;
			pid_t pid = fork();
			if (pid == 0)
				worker(&cases[idx[next]], &c->run, s);
			if (pid < 0) {
				perror("pamhil-test: fork");
				return EXIT_ERROR;
			}
			slot_pid[s] = pid;
			slot_case[s] = next++;
		}
		int st;
		pid_t pid = wait(&st);
		if (pid < 0)
			break;
		for (unsigned s = 0; s < c->jobs; s++)
			if (slot_pid[s] == pid) {
				size_t k = slot_case[s];
				collect(&cases[idx[k]], &c->run, st, &res[k]);
				print_result(&res[k]);
				slot_pid[s] = 0;
				done++;
			}
	}
	double wall_s = now_s() - t0;
	size_t passed = 0, failed = 0, errors = 0;
	for (size_t i = 0; i < n; i++) {
		passed += res[i].status == VERDICT_PASS;
		failed += res[i].status == VERDICT_FAIL;
		errors += res[i].status == VERDICT_ERROR;
	}
	printf("pamhil-test: %zu cases: %zu passed, %zu failed, %zu errors in %.1f s\n", n, passed,
	       failed, errors, wall_s);
	int rc = write_reports(c, res, n, wall_s) < 0 ? EXIT_ERROR
		 : errors > 0			     ? EXIT_ERROR
		 : failed > 0			     ? EXIT_FAILED
						     : EXIT_PASS;
	for (size_t i = 0; i < n; i++)
		case_result_free(&res[i]);
	free(res);
	return rc;
}

static int load_all(const struct cli *c, struct test_case **cases, size_t *n)
{
	char err[1024];
	for (size_t i = 0; i < c->n_files; i++)
		if (case_file_load(c->files[i], cases, n, err, sizeof err) < 0) {
			fprintf(stderr, "%s\n", err);
			return -1;
		}
	return 0;
}

static int cmd_merge(const struct cli *c)
{
	struct case_result *r = NULL;
	size_t n = 0;
	double wall_s = 0;
	char err[600];
	for (size_t i = 0; i < c->n_files; i++)
		if (report_read_json(c->files[i], &r, &n, &wall_s, err, sizeof err) < 0) {
			fprintf(stderr, "pamhil-test merge: %s\n", err);
			return EXIT_ERROR;
		}
	qsort(r, n, sizeof *r, cmp_result);
	for (size_t i = 1; i < n; i++)
		if (cmp_result(&r[i - 1], &r[i]) == 0) {
			fprintf(stderr, "pamhil-test merge: case %s/%s is in more than one report\n",
				r[i].suite, r[i].name);
			return EXIT_ERROR;
		}
	int rc = write_reports(c, r, n, wall_s) < 0 ? EXIT_ERROR : EXIT_PASS;
	size_t bad = 0;
	for (size_t i = 0; i < n; i++) {
		bad |= (size_t)(r[i].status == VERDICT_FAIL) | (size_t)(r[i].status == VERDICT_ERROR) << 1;
		case_result_free(&r[i]);
	}
	free(r);
	printf("pamhil-test merge: %zu cases from %zu reports\n", n, c->n_files);
	return rc != EXIT_PASS ? rc : (bad & 2) ? EXIT_ERROR : (bad & 1) ? EXIT_FAILED : EXIT_PASS;
}

/* The example controllers for {examples}: $PAMHIL_EXAMPLES, or the build
 * tree's examples/ beside server/pamhil-test/. */
static const char *find_examples(void)
{
	static char buf[PATH_MAX];
	const char *env = getenv("PAMHIL_EXAMPLES");
	if (env != NULL && *env)
		return env;
	char self[PATH_MAX - 64];
	self_dir(self, sizeof self);
	if (!self[0])
		return NULL;
	snprintf(buf, sizeof buf, "%s/../../examples", self);
	char *real = realpath(buf, NULL);
	if (real == NULL)
		return NULL;
	snprintf(buf, sizeof buf, "%s", real);
	free(real);
	return buf;
}

/* A Python controller's pamhil package and libpamhil-client from the build
 * tree beside this binary (its python/ copy of the package, server/client/),
 * for the controllers the runner starts: PYTHONPATH gets the package first,
 * PAMHIL_CLIENT_LIBRARY the library unless already set. Installed, neither
 * exists and nothing is set: both are found where they were installed. */
static void export_python_env(void)
{
	char self[PATH_MAX - 64], path[PATH_MAX], *real;
	self_dir(self, sizeof self);
	if (!self[0])
		return;
	const char *lib = getenv("PAMHIL_CLIENT_LIBRARY");
	snprintf(path, sizeof path, "%s/../../server/client/libpamhil-client.so", self);
	if ((lib == NULL || !*lib) && (real = realpath(path, NULL)) != NULL) {
		setenv("PAMHIL_CLIENT_LIBRARY", real, 1);
		free(real);
	}
	snprintf(path, sizeof path, "%s/../../python", self);
	if ((real = realpath(path, NULL)) == NULL)
		return;
	snprintf(path, sizeof path, "%s/pamhil/__init__.py", real);
	const char *old = getenv("PYTHONPATH");
	char *both = NULL;
	if (access(path, R_OK) == 0 &&
	    asprintf(&both, "%s%s%s", real, old && *old ? ":" : "", old ? old : "") >= 0)
		setenv("PYTHONPATH", both, 1);
	free(both);
	free(real);
}

int main(int argc, char **argv)
{
	struct cli c;
	if (parse_cli(argc, argv, &c) < 0)
		return EXIT_ERROR;
	if (strcmp(c.verb, "merge") == 0)
		return cmd_merge(&c);
	struct test_case *cases = NULL;
	size_t n = 0;
	if (load_all(&c, &cases, &n) < 0)
		return EXIT_ERROR;
	size_t *idx = calloc(n ? n : 1, sizeof *idx);
	char err[600];
	long m = idx ? case_shard(cases, n, c.shard_k, c.shard_n, idx, err, sizeof err) : -1;
	if (m < 0) {
		fprintf(stderr, "pamhil-test: %s\n", idx ? err : "out of memory");
		return EXIT_ERROR;
	}
	int rc = EXIT_PASS;
	if (strcmp(c.verb, "check") == 0 || c.list) {
		for (long i = 0; i < m; i++)
			printf("%s/%s\n", cases[idx[i]].suite, cases[idx[i]].name);
		if (strcmp(c.verb, "check") == 0)
			printf("pamhil-test check: %zu files, %zu cases\n", c.n_files, n);
	} else {
		c.run.pamhild = c.run.pamhild ? c.run.pamhild : find_pamhild(&c);
		c.run.examples_dir = find_examples();
		export_python_env();
		if (c.run.pamhild == NULL) {
			fprintf(stderr, "pamhil-test: pamhild not found: give --pamhild PATH or set PAMHIL_PAMHILD\n");
			rc = EXIT_ERROR;
		} else {
			rc = run_all(&c, cases, idx, (size_t)m);
		}
	}
	for (size_t i = 0; i < n; i++)
		case_free(&cases[i]);
	free(cases);
	free(idx);
	free(c.files);
	return rc;
}
