/* blackbox.c - the black box (see blackbox.h).
 *
 * One ring per channel of fixed-size slots {log_ns, publish_ns, sample},
 * written by the publisher alone. The writer thread reads slots behind it
 * with the sequence-lock pattern: it copies a slot, then checks that the
 * publisher has not begun to overwrite it meanwhile (`writing`, the slot
 * being written, stored before the copy into the slot with a release
 * fence; read after the copy with an acquire fence).
 */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include "blackbox.h"
#include "pam_safety.h"
#include "pamhil_types.h"
#include "runtime.h"

#define BLACKBOX_POLL_NS 10000000LL      /* the writer's look for more, 10 ms */
#define BLACKBOX_SETTLE_NS 200000000LL   /* after trip + after: late hand-offs */
#define BLACKBOX_GIVE_UP_NS 2000000000LL /* lockstep without steps */

struct slot_head {
	int64_t log_ns, publish_ns;
};

struct ring {
	unsigned char *slots;
	size_t slot_size, sample_size, cap;
	_Atomic uint64_t head;    /* entries put so far */
	_Atomic uint64_t writing; /* 1 + the entry being written */
};

struct job {
	int64_t trip_ns;
	uint64_t period;
	int cause;
	struct timespec wall; /* CLOCK_REALTIME as the trip was announced: the file name */
};

struct cursor {
	uint64_t next;    /* entry to read */
	bool have;        /* entry `next` copied into e */
	bool done;        /* past the window's end */
	unsigned char e[sizeof(struct slot_head) + 1024];
};

struct blackbox {
	struct blackbox_config cfg;
	struct cursor cur[PAMHIL_MCAP_CHANNELS]; /* the writer thread's */
	struct ring ring[PAMHIL_MCAP_CHANNELS];
	struct job jobs[BLACKBOX_PENDING];
	_Atomic unsigned jobs_in, jobs_out;
	sem_t wake;
	atomic_bool stopping;
	_Atomic unsigned files;
	pthread_t thread;
	size_t bytes;
};

static size_t sample_size(enum pamhil_mcap_channel ch)
{
	return pamhil_mcap_type(ch)->size;
}

/* entries per channel: the window and the slack at the channel's rate */
static size_t ring_entries(const struct blackbox_config *c, enum pamhil_mcap_channel ch)
{
	double w = c->before_s + c->after_s + BLACKBOX_SLACK_S;
	switch (ch) {
	case PAMHIL_MCAP_PLANT_STATE:
	case PAMHIL_MCAP_VALVE_COMMAND:   /* at most one applied per period */
	case PAMHIL_MCAP_OPERATOR_INPUT:  /* a faster stream shortens this channel's window */
		return (size_t)ceil(c->rate_hz * w) + 64;
	case PAMHIL_MCAP_SERVER_STATUS:
		return (size_t)ceil(c->status_hz * w) + 16;
	case PAMHIL_MCAP_DISTURBANCE:
		return 1024;
	case PAMHIL_MCAP_SAFETY_EVENT:
	default:
		return 256;
	}
}

static int make_rings(struct blackbox *b)
{
	for (int ch = 0; ch < PAMHIL_MCAP_CHANNELS; ch++) {
		struct ring *r = &b->ring[ch];
		r->sample_size = sample_size(ch);
		r->slot_size = (sizeof(struct slot_head) + r->sample_size + 7) & ~(size_t)7;
		r->cap = ring_entries(&b->cfg, ch);
		r->slots = calloc(r->cap, r->slot_size);
		if (r->slots == NULL)
			return -1;
		memset(r->slots, 0, r->cap * r->slot_size); /* resident now (mlockall), not in a period */
		b->bytes += r->cap * r->slot_size;
	}
	return 0;
}

void blackbox_put(struct blackbox *b, enum pamhil_mcap_channel ch, const void *sample,
		  int64_t log_ns, int64_t publish_ns)
{
	struct ring *r = &b->ring[ch];
	uint64_t i = atomic_load_explicit(&r->head, memory_order_relaxed);
	unsigned char *slot = r->slots + (i % r->cap) * r->slot_size;
	struct slot_head h = {log_ns, publish_ns};
	atomic_store_explicit(&r->writing, i + 1, memory_order_relaxed);
	atomic_thread_fence(memory_order_release);
	memcpy(slot, &h, sizeof h);
	memcpy(slot + sizeof h, sample, r->sample_size);
	atomic_store_explicit(&r->head, i + 1, memory_order_release);
}

bool blackbox_trip(struct blackbox *b, const pamhil_SafetyEvent *ev, int64_t log_ns)
{
	unsigned in = atomic_load(&b->jobs_in), out = atomic_load(&b->jobs_out);
	if (in - out >= BLACKBOX_PENDING) {
		server_log(0, "black box: %u trips already wait for their files: no file for the trip at "
			   "period %llu", BLACKBOX_PENDING, (unsigned long long)ev->period);
		return false;
	}
	struct job *j = &b->jobs[in % BLACKBOX_PENDING];
	j->trip_ns = log_ns;
	j->period = ev->period;
	j->cause = ev->cause;
	clock_gettime(CLOCK_REALTIME, &j->wall);
	atomic_store(&b->jobs_in, in + 1);
	sem_post(&b->wake);
	return true;
}

/* ---- the writer thread ---- */

/* Entry i of a ring into out (head + sample); false if not there (yet or
 * any more). */
static bool read_entry(const struct ring *r, uint64_t i, unsigned char *out)
{
	uint64_t head = atomic_load_explicit(&r->head, memory_order_acquire);
	if (i >= head || head - i > r->cap)
		return false;
	memcpy(out, r->slots + (i % r->cap) * r->slot_size, sizeof(struct slot_head) + r->sample_size);
	atomic_thread_fence(memory_order_acquire);
	uint64_t writing = atomic_load_explicit(&r->writing, memory_order_relaxed);
	return writing <= i + r->cap; /* the publisher has not begun on the entry i + cap */
}

static int64_t entry_log(const unsigned char *e)
{
	struct slot_head h;
	memcpy(&h, e, sizeof h);
	return h.log_ns;
}

/* The first entry of a ring at or after from: the oldest there is, skipping
 * older ones. Counts what is gone before from (lost). */
static void seek(const struct ring *r, struct cursor *c, int64_t from, uint64_t *lost)
{
	uint64_t head = atomic_load_explicit(&r->head, memory_order_acquire);
	c->next = head > r->cap ? head - r->cap + 1 : 0;
	c->have = c->done = false;
	while (c->next < head) {
		if (!read_entry(r, c->next, c->e)) {
			(*lost)++;
			c->next++;
			continue;
		}
		if (entry_log(c->e) >= from) {
			c->have = true;
			return;
		}
		c->next++;
	}
}

/* Refill a cursor that has no entry copied; false while none is there. */
static bool refill(const struct ring *r, struct cursor *c, uint64_t *lost)
{
	while (!c->have && !c->done) {
		uint64_t head = atomic_load_explicit(&r->head, memory_order_acquire);
		if (c->next >= head)
			return false;
		if (head - c->next > r->cap) { /* overwritten before it was read */
			*lost += head - r->cap - c->next;
			c->next = head - r->cap;
		}
		if (read_entry(r, c->next, c->e))
			c->have = true;
		else {
			(*lost)++;
			c->next++;
		}
	}
	return c->have;
}

static void file_name(const struct blackbox *b, const struct job *j, int n, char *path, size_t len)
{
	struct tm tm;
	gmtime_r(&j->wall.tv_sec, &tm);
	char when[64], suffix[16] = "";
	strftime(when, sizeof when, "%Y%m%dT%H%M%S", &tm);
	if (n > 0)
		snprintf(suffix, sizeof suffix, "-%d", n);
	snprintf(path, len, "%s/blackbox-%s.%03ldZ-%s%s.mcap", b->cfg.dir, when, j->wall.tv_nsec / 1000000,
		 pamhil_cause_name((int32_t)j->cause), suffix);
}

static struct pamhil_mcap *open_file(const struct blackbox *b, const struct job *j, char *path, size_t len)
{
	char msg[600], trip_period[32], trip_ns[32], before[32], after[32];
	snprintf(trip_period, sizeof trip_period, "%llu", (unsigned long long)j->period);
	snprintf(trip_ns, sizeof trip_ns, "%lld", (long long)j->trip_ns);
	snprintf(before, sizeof before, "%g", b->cfg.before_s);
	snprintf(after, sizeof after, "%g", b->cfg.after_s);
	const char *meta[64];
	size_t n = 0;
	for (size_t i = 0; b->cfg.metadata != NULL && b->cfg.metadata[i] != NULL && n < 50; i++)
		meta[n++] = b->cfg.metadata[i];
	const char *extra[] = {"blackbox_trip_period", trip_period, "blackbox_trip_log_time_ns", trip_ns,
			       "blackbox_cause", pamhil_cause_name((int32_t)j->cause),
			       "blackbox_before_s", before, "blackbox_after_s", after};
	for (size_t i = 0; i < sizeof extra / sizeof extra[0]; i++)
		meta[n++] = extra[i];
	meta[n] = NULL;
	struct pamhil_mcap_options o = {
		.library = "pamhild black box (libpammcap)",
		.metadata = meta,
		.writer = {.exclusive = true},
	};
	struct pamhil_mcap *m = NULL;
	for (int k = 0; k < 10 && m == NULL; k++) {
		file_name(b, j, k, path, len);
		errno = 0;
		m = pamhil_mcap_open(path, &o, msg, sizeof msg);
		if (m == NULL && errno != EEXIST)
			break;
	}
	if (m == NULL)
		server_log(0, "black box: %s", msg);
	return m;
}

/* whether the window's end is behind us: every message of it has been put */
static bool window_over(struct blackbox *b, int64_t to)
{
	if (atomic_load(&b->stopping))
		return true;
	int64_t now = b->cfg.now_ns();
	const struct ring *ps = &b->ring[PAMHIL_MCAP_PLANT_STATE];
	unsigned char e[sizeof(struct slot_head) + 1024];
	uint64_t head = atomic_load_explicit(&ps->head, memory_order_acquire);
	bool states_past = head > 0 && read_entry(ps, head - 1, e) && entry_log(e) > to;
	return (now > to + BLACKBOX_SETTLE_NS && states_past) || now > to + BLACKBOX_GIVE_UP_NS;
}

/* the earliest entry the cursors hold within the window, or -1 */
static int earliest(struct cursor *cur, int64_t to)
{
	int best = -1;
	for (int ch = 0; ch < PAMHIL_MCAP_CHANNELS; ch++) {
		if (!cur[ch].have)
			continue;
		if (entry_log(cur[ch].e) > to) { /* this channel is past the window */
			cur[ch].have = false;
			cur[ch].done = true;
			continue;
		}
		if (best < 0 || entry_log(cur[ch].e) < entry_log(cur[best].e))
			best = ch;
	}
	return best;
}

static void sleep_ns(int64_t ns)
{
	struct timespec t = {.tv_sec = ns / 1000000000, .tv_nsec = ns % 1000000000};
	nanosleep(&t, NULL);
}

/* Close a trip's file, with one log line saying what it holds. */
static void finish_file(struct blackbox *b, const struct job *j, struct pamhil_mcap *m, const char *path,
			uint64_t lost, bool failed)
{
	uint64_t n = 0;
	for (int ch = 0; ch < PAMHIL_MCAP_CHANNELS; ch++)
		n += pamhil_mcap_count(m, ch);
	uint64_t states = pamhil_mcap_count(m, PAMHIL_MCAP_PLANT_STATE);
	char msg[300], lost_text[80] = "";
	if (lost > 0)
		snprintf(lost_text, sizeof lost_text, ", %llu lost (overwritten before written)",
			 (unsigned long long)lost);
	if (failed) {
		pamhil_mcap_abandon(m);
		return;
	}
	if (pamhil_mcap_close(m, msg, sizeof msg) != 0) {
		server_log(0, "black box: %s", msg);
		return;
	}
	atomic_fetch_add(&b->files, 1);
	server_log(1, "black box: %s: %g s before and %g s after the trip at period %llu (%s), %llu messages, "
		   "%llu PlantStates%s", path, b->cfg.before_s, b->cfg.after_s, (unsigned long long)j->period,
		   pamhil_cause_name((int32_t)j->cause), (unsigned long long)n,
		   (unsigned long long)states, lost_text);
}

/* One trip's file: the window's messages in log-time order as far as they
 * are there, chasing the publisher until the window is over. */
static void write_job(struct blackbox *b, const struct job *j)
{
	char path[PATH_MAX + 128];
	struct pamhil_mcap *m = open_file(b, j, path, sizeof path);
	if (m == NULL)
		return;
	const int64_t from = j->trip_ns - (int64_t)(b->cfg.before_s * 1e9);
	const int64_t to = j->trip_ns + (int64_t)(b->cfg.after_s * 1e9);
	struct cursor *cur = b->cur;
	uint64_t lost = 0;
	bool failed = false;
	for (int ch = 0; ch < PAMHIL_MCAP_CHANNELS; ch++)
		seek(&b->ring[ch], &cur[ch], from, &lost);
	for (;;) {
		for (int ch = 0; ch < PAMHIL_MCAP_CHANNELS; ch++)
			refill(&b->ring[ch], &cur[ch], &lost);
		int ch = earliest(cur, to);
		if (ch < 0) {
			bool over = window_over(b, to);
			for (int k = 0; k < PAMHIL_MCAP_CHANNELS; k++)
				refill(&b->ring[k], &cur[k], &lost);
			if (over && earliest(cur, to) < 0)
				break;
			if (!over)
				sleep_ns(BLACKBOX_POLL_NS);
			continue;
		}
		struct slot_head h;
		memcpy(&h, cur[ch].e, sizeof h);
		if (!failed && pamhil_mcap_write(m, ch, cur[ch].e + sizeof h, h.log_ns, h.publish_ns) != 0) {
			server_log(0, "black box: %s: %s", path, pamhil_mcap_error(m));
			failed = true;
		}
		cur[ch].have = false;
		cur[ch].next++;
	}
	finish_file(b, j, m, path, lost, failed);
}

static void *writer_main(void *arg)
{
	struct blackbox *b = arg;
	pthread_setname_np(pthread_self(), "pamhil-bbox");
	/* below the publisher and comms threads on their core: a file can wait */
	setpriority(PRIO_PROCESS, (id_t)syscall(SYS_gettid), 10);
	for (;;) {
		unsigned out = atomic_load(&b->jobs_out);
		if (out != atomic_load(&b->jobs_in)) {
			write_job(b, &b->jobs[out % BLACKBOX_PENDING]);
			atomic_store(&b->jobs_out, out + 1);
			continue;
		}
		if (atomic_load(&b->stopping))
			break;
		struct timespec t;
		clock_gettime(CLOCK_REALTIME, &t);
		t.tv_nsec += 100000000;
		if (t.tv_nsec >= 1000000000) {
			t.tv_sec++;
			t.tv_nsec -= 1000000000;
		}
		sem_timedwait(&b->wake, &t);
	}
	return NULL;
}

static void free_rings(struct blackbox *b)
{
	for (int ch = 0; ch < PAMHIL_MCAP_CHANNELS; ch++)
		free(b->ring[ch].slots);
}

struct blackbox *blackbox_create(const struct blackbox_config *c, char *msg, size_t len)
{
	if (access(c->dir, W_OK | X_OK) != 0) {
		snprintf(msg, len, "black box: [log] record_dir = %s: %s", c->dir, strerror(errno));
		return NULL;
	}
	for (int ch = 0; ch < PAMHIL_MCAP_CHANNELS; ch++)
		if (sample_size(ch) > sizeof(((struct cursor *)0)->e) - sizeof(struct slot_head)) {
			snprintf(msg, len, "black box: a sample is larger than its cursor");
			return NULL;
		}
	struct blackbox *b = calloc(1, sizeof *b);
	if (b != NULL) {
		b->cfg = *c;
		if (make_rings(b) != 0) {
			free_rings(b);
			free(b);
			b = NULL;
		}
	}
	if (b == NULL) {
		snprintf(msg, len, "black box: out of memory for %g s at %g Hz", c->before_s + c->after_s,
			 c->rate_hz);
		return NULL;
	}
	if (b->cfg.now_ns == NULL)
		b->cfg.now_ns = server_now_ns;
	sem_init(&b->wake, 0, 0);
	int rc = pthread_create(&b->thread, NULL, writer_main, b);
	if (rc != 0) {
		snprintf(msg, len, "black box: cannot start its thread: %s", strerror(rc));
		sem_destroy(&b->wake);
		free_rings(b);
		free(b);
		return NULL;
	}
	return b;
}

size_t blackbox_memory_bytes(const struct blackbox *b)
{
	return b->bytes;
}

unsigned blackbox_files(const struct blackbox *b)
{
	return atomic_load(&b->files);
}

void blackbox_destroy(struct blackbox *b)
{
	if (b == NULL)
		return;
	atomic_store(&b->stopping, true);
	sem_post(&b->wake);
	pthread_join(b->thread, NULL);
	sem_destroy(&b->wake);
	free_rings(b);
	free(b);
}
