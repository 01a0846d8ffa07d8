/* recorder.c - CSV of every period (see recorder.h), in the schema of
 * idl/pamhil_recording.h with the server's own columns filled. Pressures in
 * gauge MPa as everywhere at the edges; the "true_" columns are the plant's
 * own values (sim) or the digital twin's (rig), the others what the sensors
 * report. Every number as %.17g: it reads back to the same double, so a
 * recording is the exact state sequence (tests/integration/test_golden_lockstep.py).
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "pamhil_recording.h"
#include "plant_state.h"
#include "recorder.h"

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
	pamhil_recording_write_header(r->f);
	return 0;
}

bool recorder_active(const struct recorder *r)
{
	return r->f != NULL;
}

/* The row of a period: the PlantState the publisher sends for it, and the
 * plant's own x, p and contact. */
static void row_of_sample(const struct hil_sample *s, double p_atm_Pa,
			  struct pamhil_recording_row *row)
{
	*row = (struct pamhil_recording_row){
		.have_server_columns = true,
		.true_x_m = s->true_x_m,
		.true_pressure_MPa_gauge = plant_state_gauge_MPa(s->true_p_Pa, p_atm_Pa),
		.contact = s->contact,
	};
	plant_state_of_sample(&row->state, s, 0, p_atm_Pa); /* a recording is of one rig */
}

void recorder_write(struct recorder *r, const struct hil_sample *s, double p_atm_Pa)
{
	struct pamhil_recording_row row;
	if (r->f == NULL)
		return;
	row_of_sample(s, p_atm_Pa, &row);
	pamhil_recording_write_row(r->f, &row);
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
