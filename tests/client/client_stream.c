/* client_stream.c - libpamhil-client's streaming side, what
 * tests/client/test_stream.py runs against its servers:
 *
 *   client_stream --domain N sim STATES      subscribe PlantState of a sim pamhild until STATES came
 *   client_stream --domain N lockstep STEPS  STEPS one-period steps (pamhil_client_step_reply),
 *                                            subscribing PlantState and StepReply
 *   client_stream --domain N readers         no server: which readers a session creates, from
 *                                            Cyclone's builtin DCPSSubscription topic
 * One JSON line; exit 0 when every check held (the JSON says which did not).
 */
#include <inttypes.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>
#include <pamhil/client.h>

struct seen {
	_Atomic uint64_t count;
	uint64_t first, last, gaps, out_of_order, other_rig;
	uint64_t replies, reply_last;
};

static void on_state(void *ctx, enum pamhil_client_topic topic, const void *sample)
{
	struct seen *s = ctx;
	const struct pamhil_state *st = sample;
	if (topic != PAMHIL_CLIENT_TOPIC_PLANT_STATE || st->rig_id != 1) {
		s->other_rig++;
		return;
	}
	uint64_t n = atomic_load(&s->count);
	if (n == 0)
		s->first = st->seq;
	else if (st->seq > s->last + 1)
		s->gaps += st->seq - s->last - 1;
	else if (st->seq <= s->last)
		s->out_of_order++;
	s->last = st->seq;
	atomic_store(&s->count, n + 1);
}

static void on_reply(void *ctx, enum pamhil_client_topic topic, const void *sample)
{
	struct seen *s = ctx;
	const struct pamhil_step_reply *r = sample;
	/* period 0: the first contact's probe (no period stepped) */
	if (topic == PAMHIL_CLIENT_TOPIC_STEP_REPLY && r->status == 0 && r->period > 0) {
		s->replies++;
		s->reply_last = r->period;
	}
}

static int fail(struct pamhil_client *c, const char *what)
{
	printf("{\"ok\": false, \"what\": \"%s\"}\n", what);
	fprintf(stderr, "client_stream: %s: %s\n", what, pamhil_client_error(c));
	pamhil_client_close(c);
	return 1;
}

/* sim: every PlantState of the run, none missing, waited for on ServerStatus */
static int run_sim(struct pamhil_client *c, uint64_t want)
{
	struct seen s = {0};
	if (pamhil_client_subscribe(c, PAMHIL_CLIENT_TOPIC_PLANT_STATE, on_state, &s) != 0)
		return fail(c, "subscribe");
	struct pamhil_status st;
	if (pamhil_client_status(c, 20.0, &st) != 0)
		return fail(c, "status");
	uint64_t dropped0 = st.states_dropped;
	while (atomic_load(&s.count) < want)
		if (pamhil_client_status_after(c, st.seq, 20.0, &st) != 0)
			return fail(c, "status_after");
	pamhil_client_subscribe(c, PAMHIL_CLIENT_TOPIC_PLANT_STATE, NULL, NULL);
	uint64_t n = atomic_load(&s.count);
	bool ok = s.gaps == 0 && s.out_of_order == 0 && s.other_rig == 0 && s.last - s.first + 1 == n;
	printf("{\"ok\": %s, \"states\": %" PRIu64 ", \"first\": %" PRIu64 ", \"last\": %" PRIu64
	       ", \"gaps\": %" PRIu64 ", \"out_of_order\": %" PRIu64 ", \"rate_hz\": %g"
	       ", \"server_dropped\": %" PRIu64 "}\n",
	       ok ? "true" : "false", n, s.first, s.last, s.gaps, s.out_of_order, st.rate_hz,
	       st.states_dropped - dropped0);
	pamhil_client_close(c);
	return ok ? 0 : 1;
}

/* lockstep: each step's state and reply by subscription too */
static int run_lockstep(struct pamhil_client *c, uint32_t steps)
{
	struct seen s = {0};
	if (pamhil_client_subscribe(c, PAMHIL_CLIENT_TOPIC_PLANT_STATE, on_state, &s) != 0 ||
	    pamhil_client_subscribe(c, PAMHIL_CLIENT_TOPIC_STEP_REPLY, on_reply, &s) != 0)
		return fail(c, "subscribe");
	struct pamhil_status st0, st1;
	if (pamhil_client_status(c, 20.0, &st0) != 0)
		return fail(c, "status");
	uint64_t mismatched = 0, period = 0;
	for (uint32_t k = 0; k < steps; k++) {
		struct pamhil_state x;
		struct pamhil_step_reply r;
		if (pamhil_client_step_reply(c, 1, &x, &r) != 0)
			return fail(c, "step_reply");
		mismatched += r.status != 0 || r.period != x.seq || r.t_sim_s != x.t_sim_s;
		period = r.period;
	}
	if (pamhil_client_flush(c, 20.0) != 0)
		return fail(c, "flush");
	if (pamhil_client_status_after(c, st0.seq, 20.0, &st1) != 0)
		return fail(c, "status_after");
	/* the subscription runs on the listener thread: its last state may come
	 * just after the step returned; the server's next status follows it */
	while (atomic_load(&s.count) < steps)
		if (pamhil_client_status_after(c, st1.seq, 20.0, &st1) != 0)
			return fail(c, "status_after (the subscription's last states)");
	uint64_t n = atomic_load(&s.count);
	bool ok = mismatched == 0 && s.gaps == 0 && s.out_of_order == 0 && n == steps && s.last == period &&
		  s.replies == steps && s.reply_last == period && st1.seq > st0.seq;
	printf("{\"ok\": %s, \"steps\": %u, \"states\": %" PRIu64 ", \"gaps\": %" PRIu64 ", \"replies\": %" PRIu64
	       ", \"mismatched\": %" PRIu64 ", \"period\": %" PRIu64 ", \"status_seq\": [%" PRIu64 ", %" PRIu64 "]}\n",
	       ok ? "true" : "false", steps, n, s.gaps, s.replies, mismatched, period, st0.seq, st1.seq);
	pamhil_client_close(c);
	return ok ? 0 : 1;
}

/* the readers of the domain on a topic, from this process's view of the
 * builtin DCPSSubscription topic (local readers are in it at once) */
static int readers_of(dds_entity_t pp, const char *topic)
{
	dds_entity_t rd = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, NULL, NULL);
	if (rd < 0)
		return -1;
	void *ptr[64] = {NULL};
	dds_sample_info_t info[64];
	int n = 0;
	dds_return_t got = dds_read(rd, ptr, info, 64, 64);
	for (int i = 0; i < got; i++) {
		const dds_builtintopic_endpoint_t *e = ptr[i];
		if (info[i].valid_data && info[i].instance_state == DDS_IST_ALIVE && !strcmp(e->topic_name, topic))
			n++;
	}
	if (got > 0)
		dds_return_loan(rd, ptr, got);
	dds_delete(rd);
	return n;
}

static int run_readers(uint32_t domain)
{
	dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
	if (pp < 0) {
		fprintf(stderr, "client_stream: cannot create a participant: %s\n", dds_strretcode(pp));
		return 1;
	}
	char err[256];
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	o.domain = domain;
	o.readers = PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_SERVER_STATUS);
	struct pamhil_client *only = pamhil_client_open(&o, err, sizeof err);
	if (only == NULL) {
		fprintf(stderr, "client_stream: %s\n", err);
		return 1;
	}
	int status_only[2] = {readers_of(pp, "pamhil_ServerStatus"), readers_of(pp, "pamhil_PlantState")};
	int step_refused = pamhil_client_step(only, 1, NULL) != 0 && strstr(pamhil_client_error(only), "readers") &&
			   pamhil_client_latest(only, 0.0, NULL) != 0 && strstr(pamhil_client_error(only), "readers");
	/* a subscription adds its reader */
	struct seen s = {0};
	int sub_rc = pamhil_client_subscribe(only, PAMHIL_CLIENT_TOPIC_PLANT_STATE, on_state, &s);
	int subscribed = readers_of(pp, "pamhil_PlantState");
	pamhil_client_close(only);
	o.readers = 0;
	struct pamhil_client *dflt = pamhil_client_open(&o, err, sizeof err);
	if (dflt == NULL) {
		fprintf(stderr, "client_stream: %s\n", err);
		return 1;
	}
	int by_default = readers_of(pp, "pamhil_PlantState");
	pamhil_client_close(dflt);
	o.readers = 0xffffffffu;
	struct pamhil_client *bad = pamhil_client_open(&o, err, sizeof err);
	int refused = bad == NULL && strstr(err, "readers") != NULL;
	pamhil_client_close(bad);
	dds_delete(pp);
	bool ok = status_only[0] == 1 && status_only[1] == 0 && step_refused && sub_rc == 0 && subscribed == 1 &&
		  by_default == 1 && refused;
	printf("{\"ok\": %s, \"status_only\": {\"ServerStatus\": %d, \"PlantState\": %d}, \"step_refused\": %s"
	       ", \"subscribed_PlantState\": %d, \"default_PlantState\": %d, \"bad_readers_refused\": %s}\n",
	       ok ? "true" : "false", status_only[0], status_only[1], step_refused ? "true" : "false", subscribed,
	       by_default, refused ? "true" : "false");
	if (!refused)
		fprintf(stderr, "client_stream: readers 0xffffffff: %s\n", bad == NULL ? err : "accepted");
	return ok ? 0 : 1;
}

int main(int argc, char **argv)
{
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	o.timeout_s = 20.0; /* a loaded machine: discovery may take seconds */
	int i = 1;
	for (; i + 1 < argc && !strcmp(argv[i], "--domain"); i += 2)
		o.domain = (uint32_t)strtoul(argv[i + 1], NULL, 0);
	if (i >= argc) {
		fprintf(stderr, "usage: client_stream [--domain N] sim STATES | lockstep STEPS | readers\n");
		return 2;
	}
	if (!strcmp(argv[i], "readers"))
		return run_readers(o.domain);
	if (i + 1 >= argc)
		return 2;
	unsigned long n = strtoul(argv[i + 1], NULL, 0);
	if (n < 1 || n > 1000000) {
		fprintf(stderr, "client_stream: %s = %lu: must be in [1, 1000000]\n", argv[i], n);
		return 2;
	}
	char err[256];
	struct pamhil_client *c = pamhil_client_open(&o, err, sizeof err);
	if (c == NULL) {
		fprintf(stderr, "client_stream: %s\n", err);
		return 1;
	}
	if (pamhil_client_wait_server(c, o.timeout_s, NULL) != 0)
		return fail(c, "wait_server");
	if (!strcmp(argv[i], "sim"))
		return run_sim(c, n);
	if (!strcmp(argv[i], "lockstep"))
		return run_lockstep(c, (uint32_t)n);
	pamhil_client_close(c);
	return 2;
}
