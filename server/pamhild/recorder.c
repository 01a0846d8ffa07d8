/* recorder.c - CSV of every period (see recorder.h), in the schema of
 * idl/pamhil_recording.h with the server's own columns filled. Pressures in
 * gauge MPa as everywhere at the edges; the "true_" columns are the plant's
 * own values (sim) or the digital twin's (rig), the others what the sensors
 * report. Every number as %.17g: it reads back to the same double, so a
 * recording is the exact state sequence (tests/integration/test_golden_lockstep.py).
 */
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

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

/* file: the stream to write (owned from here on), or NULL to open path */
static int open_mcap(struct recorder *r, const char *path, FILE *file, char *msg, size_t len)
{
	struct pamhil_mcap_options o = mcap_options;
	o.metadata = r->mcap_metadata;
	o.writer.file = file;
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

static void start_csv(struct recorder *r, FILE *f, const char *path)
{
	r->f = f;
	r->buf = malloc(1 << 20);
	if (r->buf != NULL)
		setvbuf(r->f, r->buf, _IOFBF, 1 << 20);
	snprintf(r->path, sizeof r->path, "%s", path);
	r->rows = 0;
	pamhil_recording_write_header(r->f);
}

int recorder_open(struct recorder *r, const char *path, char *msg, size_t len)
{
	if (recorder_active(r))
		recorder_close(r);
	r->by_command = false;
	if (pamhil_mcap_is_mcap_path(path))
		return open_mcap(r, path, NULL, msg, len);
	FILE *f = fopen(path, "w");
	if (f == NULL) {
		snprintf(msg, len, "record %s: %s", path, strerror(errno));
		return -1;
	}
	start_csv(r, f, path);
	return 0;
}

static const char *open_at_error(int err)
{
	switch (err) {
	case EEXIST:
		return "exists: a recording never replaces a file";
	case ELOOP:
		return "is a symbolic link: a recording never follows one";
	default:
		return strerror(err);
	}
}

int recorder_open_at(struct recorder *r, int dirfd, const char *dir, const char *name, char *msg,
		     size_t len)
{
	char path[sizeof r->path];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	if (recorder_active(r)) {
		const char *base = strrchr(r->path, '/');
		snprintf(msg, len, "a recording is running: %s (%s); RECORD_STOP first",
			 base != NULL ? base + 1 : r->path, r->by_command ? "RECORD_START" : "--record");
		return -1;
	}
	int fd = openat(dirfd, name, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, RECORDER_FILE_MODE);
	if (fd < 0) {
		int err = errno;
		struct stat st;
		if (err == EEXIST && fstatat(dirfd, name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISLNK(st.st_mode))
			err = ELOOP; /* O_EXCL: a symbolic link counts as existing, followed or not */
		snprintf(msg, len, "%s in [log] record_dir %s", name, open_at_error(err));
		return -1;
	}
	/* exactly the mode, whatever the umask: the file is this descriptor's own */
	FILE *f = fchmod(fd, RECORDER_FILE_MODE) == 0 ? fdopen(fd, "w") : NULL;
	if (f == NULL) {
		snprintf(msg, len, "%s in [log] record_dir: %s", name, strerror(errno));
		close(fd);
		unlinkat(dirfd, name, 0);
		return -1;
	}
	r->by_command = true;
	if (pamhil_mcap_is_mcap_path(name)) {
		char why[300];
		if (open_mcap(r, path, f, why, sizeof why) != 0) {
			snprintf(msg, len, "%s", why);
			unlinkat(dirfd, name, 0);
			return -1;
		}
		return 0;
	}
	start_csv(r, f, path);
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
