/* case_ini.c - see case_ini.h. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_ini.h"
#include "pam_safety.h"

static void write_kvs(FILE *f, const struct case_kv *kv, size_t n)
{
	for (size_t i = 0; i < n; i++)
		fprintf(f, "%s = %s\n", kv[i].key, kv[i].value);
}

int case_ini_write(const struct test_case *c, const struct case_ini_paths *p, const char *path,
		   char *err, size_t errlen)
{
	FILE *f = fopen(path, "w");
	if (f == NULL) {
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		return -1;
	}
	fprintf(f, "; pamhil-test: case %s/%s from %s\n[server]\n", c->suite, c->name, c->file);
	fprintf(f, "mode = %s\nrate_hz = %.17g\nrig_id = 1\nseed = %llu\n",
		c->mode == CASE_MODE_SIM ? "sim" : "lockstep", c->rate_hz, (unsigned long long)c->seed);
	if (p->stimulus != NULL)
		fprintf(f, "stimulus = %s\n", p->stimulus);
	if (!isnan(c->initial_x_m))
		fprintf(f, "initial_x_m = %.17g\n", c->initial_x_m);
	if (!isnan(c->initial_pressure_MPa_gauge))
		fprintf(f, "initial_pressure_MPa_gauge = %.17g\n", c->initial_pressure_MPa_gauge);
	write_kvs(f, c->server, c->n_server);
	fprintf(f, "\n[dds]\ndomain = %u\n", p->domain);
	if (p->security != NULL)
		fprintf(f, "security = %s\n", p->security);
	fprintf(f, "\n[log]\nrecord = %s\nverbosity = 1\n", p->recording);
	fputs("\n[plant]\n", f);
	write_kvs(f, c->plant, c->n_plant);
	fputs("\n[safety]\n", f);
	write_kvs(f, c->safety, c->n_safety);
	if (fclose(f) != 0) {
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		return -1;
	}
	return 0;
}

double case_watchdog_timeout_s(const struct test_case *c)
{
	for (size_t i = 0; i < c->n_safety; i++)
		if (strcmp(c->safety[i].key, "watchdog_timeout_s") == 0)
			return strtod(c->safety[i].value, NULL);
	struct pam_safety_config d; /* pamhild's default at the case's rate */
	pam_safety_config_default(&d, 1.0 / c->rate_hz);
	return d.watchdog_timeout_s;
}
