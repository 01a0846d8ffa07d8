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
#include "runtime.h"

#ifndef PAMHIL_VERSION
#define PAMHIL_VERSION "0"
#endif

/* MCAP: what each channel of the server's recording holds */
static const struct pamhil_mcap_options mcap_options = {
	.library = "pamhild " PAMHIL_VERSION " (libpammcap)",
	.source = {
		[PAMHIL_MCAP_PLANT_STATE] = "pamhild: every period",
		[PAMHIL_MCAP_VALVE_COMMAND] = "pamhild: each command as the RT thread applied it (log time: the period start)",
		[PAMHIL_MCAP_OPERATOR_INPUT] = "pamhild: each input the server accepted (log time: its arrival)",
		[PAMHIL_MCAP_DISTURBANCE] = "pamhild: each fault the server accepted (log time: its arrival)",
		[PAMHIL_MCAP_SAFETY_EVENT] = "pamhild: every safety transition",
		[PAMHIL_MCAP_SERVER_STATUS] = "pamhild: every status published",
	},
};

static int open_mcap(struct recorder *r, const char *path, char *msg, size_t len)
{
	struct pamhil_mcap_options o = mcap_options;
	o.metadata = r->mcap_metadata;
	r->mcap = pamhil_mcap_open(path, &o, msg, len);
	if (r->mcap == NULL) {
		char why[300];
		snprintf(why, sizeof why, "%s", msg);
		snprintf(msg, len, "record %s", why);
		return -1;
	}
	snprintf(r->path, sizeof r->path, "%s", path);
	r->rows = 0;
	return 0;
}

int recorder_open(struct recorder *r, const char *path, char *msg, size_t len)
{
	if (recorder_active(r))
		recorder_close(r);
	if (pamhil_mcap_is_mcap_path(path))
		return open_mcap(r, path, msg, len);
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
	return r->f != NULL || r->mcap != NULL;
}

bool recorder_is_mcap(const struct recorder *r)
{
	return r->mcap != NULL;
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

void recorder_put(struct recorder *r, enum pamhil_mcap_channel ch, const void *sample,
		  int64_t log_ns, int64_t publish_ns)
{
	if (r->mcap == NULL)
		return;
	if (pamhil_mcap_write(r->mcap, ch, sample, log_ns, publish_ns) != 0) {
		server_log(0, "record %s: %s: recording stopped", r->path, pamhil_mcap_error(r->mcap));
		pamhil_mcap_abandon(r->mcap);
		r->mcap = NULL;
		return;
	}
	if (ch == PAMHIL_MCAP_PLANT_STATE)
		r->rows++;
}

void recorder_tick(struct recorder *r, int64_t now_ns)
{
	if (r->mcap != NULL && pamhil_mcap_tick(r->mcap, now_ns) != 0) {
		server_log(0, "record %s: %s: recording stopped", r->path, pamhil_mcap_error(r->mcap));
		pamhil_mcap_abandon(r->mcap);
		r->mcap = NULL;
	}
}

static void close_mcap(struct recorder *r)
{
	char msg[300];
	if (pamhil_mcap_close(r->mcap, msg, sizeof msg) != 0)
		server_log(0, "record %s: %s", r->path, msg);
	r->mcap = NULL;
}

void recorder_close(struct recorder *r)
{
	if (r->mcap != NULL)
		close_mcap(r);
	if (r->f == NULL)
		return;
	fclose(r->f);
	r->f = NULL;
	free(r->buf);
	r->buf = NULL;
}
