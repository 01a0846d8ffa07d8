/* rec_table.c - pamhil-test's rules on a recording read by idl/'s reader
 * (rec_table.h). */
#include <math.h>
#include <stdio.h>

#include "rec_table.h"

#define TIME_COLUMN "t_s"

static int need_time(void *ctx, const struct pamhil_rec_table *t, struct pamhil_rec_error *e)
{
	int *tcol = ctx;
	*tcol = pamhil_rec_column(t, TIME_COLUMN);
	if (*tcol >= 0)
		return 0;
	snprintf(e->what, sizeof e->what, "no %s column (the plant time of pamhild's recording)",
		 TIME_COLUMN);
	return -1;
}

static int time_goes_on(void *ctx, const struct pamhil_rec_table *t, size_t row,
			struct pamhil_rec_error *e)
{
	int tcol = *(int *)ctx;
	double ts = pamhil_rec_at(t, row, tcol);
	e->cell = tcol;
	if (!isfinite(ts)) {
		snprintf(e->what, sizeof e->what, "%s: a plant time is needed", TIME_COLUMN);
		return -1;
	}
	double prev = row > 0 ? pamhil_rec_at(t, row - 1, tcol) : ts;
	if (ts < prev) {
		snprintf(e->what, sizeof e->what, "%s: %.17g after %.17g: plant time must not decrease",
			 TIME_COLUMN, ts, prev);
		return -1;
	}
	return 0;
}

int rec_table_read(const char *path, struct pamhil_rec_table *t, char *err, size_t errlen)
{
	int tcol = -1;
	const struct pamhil_rec_read_options o = {need_time, time_goes_on, &tcol};
	struct pamhil_rec_error e;
	if (pamhil_rec_read(path, &o, t, &e) == 0)
		return 0;
	pamhil_rec_error_format(path, &e, err, errlen);
	return -1;
}
