/* pamcan_latency.c - pamcan-latency, the CAN-path latency benchmark's probe
 * (tests/can/bench_can_latency.sh runs it inside the qemu guest). The guest
 * is one machine with one clock, so every time here is the guest's
 * CLOCK_MONOTONIC; kernel receive timestamps (SO_TIMESTAMPNS, CLOCK_REALTIME)
 * are moved onto it by the realtime - monotonic offset, measured at start
 * and end (no NTP in the guest: the offset stays put, the drift is printed).
 *
 *   pamcan-latency listen -i IFACE [--node N] [--domain D] [--rig-id R] [--rt PRIO] [--csv FILE]
 *       until SIGTERM/SIGINT: every SYNC, NMT start and TPDO2 on IFACE with its
 *       kernel timestamp, and every PlantState (DDS) with its arrival time.
 *       At the end each PlantState is matched to the TPDO2 it carries (same
 *       x and pressure, decoded with the default [can] scaling), each TPDO2 to
 *       the SYNC it answers (the k-th after the NMT start: the node answers
 *       every SYNC in order), and the legs are printed:
 *         SYNC -> TPDO2          the node's answer (kernel to kernel)
 *         TPDO2 -> PlantState    pamhild: the next period's rx + the period
 *                                (PlantState.t_mono_ns, end of the period)
 *         PlantState -> client   publisher thread + DDS to this subscriber
 *         SYNC -> client         the whole CAN path
 *       --csv FILE: every SYNC / TPDO2 pair and every matched PlantState, raw.
 *   pamcan-latency echo -i IFACE [--rt PRIO]
 *       answer every frame 0x7F0 with 0x7F1 (same data), until SIGTERM
 *   pamcan-latency ping -i IFACE [--count N] [--rate HZ] [--rt PRIO]
 *       send 0x7F0 frames, time each echo: kernel timestamp of the echo minus
 *       that of our own frame (CAN_RAW_RECV_OWN_MSGS): the CAN round trip
 *       floor (two socket deliveries and one wake of the echoing process)
 * Results are lines "RESULT name n N p50 X p99 Y max Z" (microseconds).
 * A benchmark probe, not an RT program.
 */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <net/if.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>
#include <linux/can.h>
#include <linux/can/raw.h>

#include "can_config.h"
#include "canopen401.h"
#include "pamhil_topics.h"

#define FRAMES_MAX (1 << 20)
#define STATES_MAX (1 << 19)
#define PING_ID 0x7F0
#define ECHO_ID 0x7F1

static volatile sig_atomic_t stop;
static void on_signal(int sig) { (void)sig; stop = 1; }

static int64_t clock_ns(clockid_t c)
{
	struct timespec t;
	clock_gettime(c, &t);
	return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

/* realtime - monotonic, from the tightest of 20 bracketed readings */
static int64_t realtime_offset_ns(void)
{
	int64_t best_gap = INT64_MAX, off = 0;
	for (int i = 0; i < 20; i++) {
		int64_t a = clock_ns(CLOCK_MONOTONIC), r = clock_ns(CLOCK_REALTIME),
			b = clock_ns(CLOCK_MONOTONIC);
		if (b - a < best_gap) {
			best_gap = b - a;
			off = r - (a + b) / 2;
		}
	}
	return off;
}

static void set_rt(int prio)
{
	if (prio <= 0)
		return;
	struct sched_param sp = {.sched_priority = prio};
	if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
		fprintf(stderr, "pamcan-latency: SCHED_FIFO %d: %s (normal scheduling)\n", prio,
			strerror(errno));
}

static int open_can(const char *iface, bool recv_own)
{
	int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
	if (s < 0) {
		fprintf(stderr, "pamcan-latency: socket(PF_CAN): %s\n", strerror(errno));
		return -1;
	}
	int one = 1, buf = 8 << 20;
	struct ifreq ifr;
	memset(&ifr, 0, sizeof ifr);
	snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", iface);
	if (ioctl(s, SIOCGIFINDEX, &ifr) != 0) {
		fprintf(stderr, "pamcan-latency: %s: %s\n", iface, strerror(errno));
		close(s);
		return -1;
	}
	struct sockaddr_can addr = {.can_family = AF_CAN, .can_ifindex = ifr.ifr_ifindex};
	if (setsockopt(s, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) != 0 ||
	    setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0 ||
	    (setsockopt(s, SOL_SOCKET, SO_RCVBUFFORCE, &buf, sizeof buf) != 0 &&
	     setsockopt(s, SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf) != 0) ||
	    (recv_own && setsockopt(s, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &one, sizeof one) != 0) ||
	    bind(s, (struct sockaddr *)&addr, sizeof addr) != 0) {
		fprintf(stderr, "pamcan-latency: %s: socket setup: %s\n", iface, strerror(errno));
		close(s);
		return -1;
	}
	/* wake now and then to look at the stop flag */
	struct timeval tv = {.tv_sec = 0, .tv_usec = 100000};
	setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
	return s;
}

/* one frame with its kernel receive time (realtime) and the socket's drop
 * counter; 1, 0 on timeout / signal, -1 on error */
static int recv_frame(int s, struct can_frame *f, int64_t *rt_ns, uint32_t *drops)
{
	char ctrl[CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(uint32_t))];
	struct iovec iov = {.iov_base = f, .iov_len = sizeof *f};
	struct msghdr msg = {.msg_iov = &iov, .msg_iovlen = 1, .msg_control = ctrl,
			     .msg_controllen = sizeof ctrl};
	ssize_t n = recvmsg(s, &msg, 0);
	if (n < 0)
		return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -1;
	if (n != (ssize_t)sizeof *f)
		return 0; /* CAN FD or short: not ours */
	*rt_ns = 0;
	for (struct cmsghdr *c = CMSG_FIRSTHDR(&msg); c != NULL; c = CMSG_NXTHDR(&msg, c)) {
		if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
			struct timespec t;
			memcpy(&t, CMSG_DATA(c), sizeof t);
			*rt_ns = (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
		} else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
			memcpy(drops, CMSG_DATA(c), sizeof *drops);
		}
	}
	return 1;
}

/* ---- statistics ---- */

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

static void result(const char *name, double *us, size_t n)
{
	if (n == 0) {
		printf("RESULT %s n 0 p50 nan p99 nan max nan\n", name);
		return;
	}
	qsort(us, n, sizeof *us, cmp_double);
	size_t i50 = (size_t)(0.50 * (double)(n - 1) + 0.5), i99 = (size_t)(0.99 * (double)(n - 1) + 0.5);
	printf("RESULT %s n %zu p50 %.1f p99 %.1f max %.1f\n", name, n, us[i50], us[i99], us[n - 1]);
}

/* ---- echo / ping ---- */

static int run_echo(const char *iface)
{
	int s = open_can(iface, false);
	if (s < 0)
		return 1;
	uint64_t echoed = 0;
	while (!stop) {
		struct can_frame f;
		int64_t t;
		uint32_t drops = 0;
		int rc = recv_frame(s, &f, &t, &drops);
		if (rc < 0)
			break;
		if (rc == 0 || f.can_id != PING_ID)
			continue;
		f.can_id = ECHO_ID;
		if (write(s, &f, sizeof f) == (ssize_t)sizeof f)
			echoed++;
	}
	fprintf(stderr, "pamcan-latency echo: %" PRIu64 " frames echoed\n", echoed);
	close(s);
	return 0;
}

static int run_ping(const char *iface, long count, double rate_hz)
{
	int s = open_can(iface, true);
	if (s < 0)
		return 1;
	double *rtt = calloc((size_t)count, sizeof *rtt);
	int64_t *sent = calloc((size_t)count, sizeof *sent);
	if (rtt == NULL || sent == NULL) {
		fprintf(stderr, "pamcan-latency: out of memory\n");
		return 1;
	}
	int64_t period = (int64_t)(1e9 / rate_hz), next = clock_ns(CLOCK_MONOTONIC);
	size_t n = 0;
	uint32_t drops = 0;
	/* the kernel turns receive timestamps on a moment after the socket asks
	 * (until then frames are stamped when read): WARMUP pings not counted */
	const long warmup = 200;
	for (long i = -warmup; i < count && !stop; i++) {
		struct timespec t = {.tv_sec = next / 1000000000, .tv_nsec = next % 1000000000};
		clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL);
		next += period;
		struct can_frame f = {.can_id = PING_ID, .can_dlc = 8};
		memcpy(f.data, &i, sizeof i);
		if (write(s, &f, sizeof f) != (ssize_t)sizeof f)
			continue;
		/* our own frame, then the echo (anything else: skipped) */
		int64_t own = 0, deadline = clock_ns(CLOCK_MONOTONIC) + 100000000;
		while (!stop && clock_ns(CLOCK_MONOTONIC) < deadline) {
			struct can_frame r;
			int64_t ts;
			if (recv_frame(s, &r, &ts, &drops) <= 0)
				continue;
			long k;
			memcpy(&k, r.data, sizeof k);
			if (k != i)
				continue;
			if (r.can_id == PING_ID) {
				own = ts;
			} else if (r.can_id == ECHO_ID && own != 0) {
				if (i >= 0)
					rtt[n++] = (double)(ts - own) * 1e-3;
				break;
			}
		}
	}
	printf("ping: %zu of %ld echoed, socket drops %u\n", n, count, drops);
	result("can_echo_rtt_us", rtt, n);
	free(rtt);
	free(sent);
	close(s);
	return n > 0 ? 0 : 1;
}

/* ---- listen ---- */

enum { F_SYNC, F_NMT_START, F_TPDO2 };

struct frame_rec {
	int64_t rt_ns; /* kernel receive time, CLOCK_REALTIME */
	uint8_t kind;
	uint8_t len;
	uint8_t data[8];
};

struct state_rec {
	uint64_t seq;
	int64_t t_mono_ns, arrival_ns;
	double x_m, p_MPa;
};

struct capture {
	const char *iface;
	unsigned node;
	struct frame_rec *frames;
	size_t n_frames;
	uint32_t drops;
	int rc;
};

static void *can_thread(void *arg)
{
	struct capture *c = arg;
	int s = open_can(c->iface, false);
	if (s < 0) {
		c->rc = -1;
		return NULL;
	}
	while (!stop && c->n_frames < FRAMES_MAX) {
		struct can_frame f;
		int64_t ts;
		int rc = recv_frame(s, &f, &ts, &c->drops);
		if (rc < 0) {
			c->rc = -1;
			break;
		}
		if (rc == 0 || (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)))
			continue;
		struct frame_rec *r = &c->frames[c->n_frames];
		if (f.can_id == 0x080)
			r->kind = F_SYNC;
		else if (f.can_id == 0x000 && f.can_dlc == 2 && f.data[0] == 0x01 &&
			 (f.data[1] == c->node || f.data[1] == 0))
			r->kind = F_NMT_START;
		else if (f.can_id == 0x280 + c->node)
			r->kind = F_TPDO2;
		else
			continue;
		r->rt_ns = ts;
		r->len = f.can_dlc;
		memcpy(r->data, f.data, 8);
		c->n_frames++;
	}
	close(s);
	return NULL;
}

static int collect_states(unsigned domain, unsigned rig_id, struct state_rec *st, size_t *n_out)
{
	dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
	if (pp < 0) {
		fprintf(stderr, "pamcan-latency: DDS participant: %s\n", dds_strretcode(pp));
		return -1;
	}
	struct pamhil_topics topics;
	dds_return_t rc = pamhil_topics_create(pp, &topics);
	dds_entity_t rd = rc < 0 ? rc : pamhil_create_reader(pp, &topics, PAMHIL_TOPIC_PLANT_STATE,
							      DDS_INFINITY);
	dds_entity_t ws = rd < 0 ? rd : dds_create_waitset(pp);
	dds_entity_t cond = ws < 0 ? ws : dds_create_readcondition(rd, DDS_ANY_STATE);
	if (cond < 0 || (rc = dds_waitset_attach(ws, cond, 0)) < 0) {
		fprintf(stderr, "pamcan-latency: DDS reader: %s\n",
			dds_strretcode(cond < 0 ? cond : rc));
		dds_delete(pp);
		return -1;
	}
	size_t n = 0;
	while (!stop && n < STATES_MAX) {
		if (dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100)) < 0)
			break;
		for (;;) {
			pamhil_PlantState buf[16];
			void *ptrs[16];
			dds_sample_info_t info[16];
			for (int i = 0; i < 16; i++)
				ptrs[i] = &buf[i];
			dds_return_t k = dds_take(rd, ptrs, info, 16, 16);
			int64_t now = clock_ns(CLOCK_MONOTONIC);
			if (k <= 0)
				break;
			for (int i = 0; i < k && n < STATES_MAX; i++) {
				if (!info[i].valid_data || buf[i].rig_id != rig_id)
					continue;
				st[n++] = (struct state_rec){buf[i].seq, buf[i].t_mono_ns, now, buf[i].x_m,
							     buf[i].pressure_MPa_gauge};
			}
		}
	}
	dds_delete(pp);
	*n_out = n;
	return 0;
}

struct tpdo2 {
	int64_t t_ns;    /* monotonic */
	int64_t sync_ns; /* the SYNC it answers */
	double x_m, p_MPa;
	bool fresh;      /* its values differ from the TPDO2 before it */
};

static int analyse(struct capture *c, const struct state_rec *st, size_t n_st, int64_t off_ns,
		   double period_us, FILE *csv)
{
	struct pam_can_config cfg;
	struct pam_co_map map;
	char msg[200], node[8];
	pam_can_config_default(&cfg);
	snprintf(node, sizeof node, "%u", c->node);
	if (pam_can_config_set(&cfg, "node_id", node, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamcan-latency: %s\n", msg);
		return 1;
	}
	pam_can_config_to_map(&cfg, &map);

	/* SYNCs after the (last) NMT start, TPDO2s in order: the k-th answers the k-th */
	size_t start = SIZE_MAX;
	for (size_t i = 0; i < c->n_frames; i++)
		if (c->frames[i].kind == F_NMT_START)
			start = i;
	if (start == SIZE_MAX) {
		fprintf(stderr, "pamcan-latency: no NMT start captured: cannot pair TPDO2s with their "
				"SYNCs (start the probe before pamhild)\n");
		return 1;
	}
	int64_t *syncs = malloc(c->n_frames * sizeof *syncs);
	struct tpdo2 *tp = malloc(c->n_frames * sizeof *tp);
	double *leg[4];
	for (int i = 0; i < 4; i++)
		leg[i] = malloc((n_st + c->n_frames + 1) * sizeof(double));
	if (syncs == NULL || tp == NULL || !leg[0] || !leg[1] || !leg[2] || !leg[3]) {
		fprintf(stderr, "pamcan-latency: out of memory\n");
		return 1;
	}
	size_t n_sync = 0, n_tp = 0, bad = 0, causality = 0;
	for (size_t i = start; i < c->n_frames; i++) {
		const struct frame_rec *r = &c->frames[i];
		int64_t t = r->rt_ns - off_ns;
		if (r->kind == F_SYNC) {
			syncs[n_sync++] = t;
		} else if (r->kind == F_TPDO2) {
			struct canfd_frame f = {.can_id = 0x280 + c->node, .len = r->len};
			memcpy(f.data, r->data, 8);
			struct pam_co_inputs in;
			if (pam_co_decode_tpdo2(&map, &f, &in) != 0 || n_tp >= n_sync) {
				bad++;
				continue;
			}
			struct tpdo2 *p = &tp[n_tp];
			p->t_ns = t;
			p->sync_ns = syncs[n_tp];
			p->x_m = pam_can_position_to_contraction_m(&cfg, in.position_m);
			p->p_MPa = (pam_can_pressure_to_abs_Pa(&cfg, in.pressure_Pa) - cfg.p_atm_Pa) / 1e6;
			p->fresh = n_tp == 0 || p->x_m != tp[n_tp - 1].x_m || p->p_MPa != tp[n_tp - 1].p_MPa;
			if (p->sync_ns > p->t_ns)
				causality++;
			if (csv != NULL)
				fprintf(csv, "tpdo2,%zu,%" PRId64 ",%" PRId64 ",%.9f,%.9f\n", n_tp, p->sync_ns,
					p->t_ns, p->x_m, p->p_MPa);
			n_tp++;
		}
	}
	/* each PlantState whose values changed: the newest TPDO2 received before
	 * its period ended with the same values, if that one was fresh */
	size_t n_leg = 0, unmatched = 0, ambiguous = 0, j = 0;
	for (size_t i = 0; i < n_st; i++) {
		const struct state_rec *s = &st[i];
		if (i > 0 && s->x_m == st[i - 1].x_m && s->p_MPa == st[i - 1].p_MPa)
			continue; /* carries the same sample as the state before */
		while (j < n_tp && tp[j].t_ns < s->t_mono_ns)
			j++;
		long k = (long)j - 1;
		while (k >= 0 && j - (size_t)k <= 64 &&
		       !(fabs(tp[k].x_m - s->x_m) < 1e-9 && fabs(tp[k].p_MPa - s->p_MPa) < 1e-7))
			k--;
		if (k < 0 || j - (size_t)k > 64) {
			unmatched++;
			continue;
		}
		if (!tp[k].fresh) {
			ambiguous++;
			continue;
		}
		leg[0][n_leg] = (double)(tp[k].t_ns - tp[k].sync_ns) * 1e-3;
		leg[1][n_leg] = (double)(s->t_mono_ns - tp[k].t_ns) * 1e-3;
		leg[2][n_leg] = (double)(s->arrival_ns - s->t_mono_ns) * 1e-3;
		leg[3][n_leg] = (double)(s->arrival_ns - tp[k].sync_ns) * 1e-3;
		if (csv != NULL)
			fprintf(csv, "state,%" PRIu64 ",%ld,%" PRId64 ",%" PRId64 "\n", s->seq, k,
				s->t_mono_ns, s->arrival_ns);
		n_leg++;
	}
	printf("listen: %zu frames (%zu SYNC after the NMT start, %zu TPDO2, %zu undecodable or "
	       "unpaired, %zu answered before their SYNC), socket drops %u; %zu PlantStates, %zu "
	       "matched, %zu unmatched, %zu with a repeated sample; period %.0f us\n",
	       c->n_frames, n_sync, n_tp, bad, causality, c->drops, n_st, n_leg, unmatched, ambiguous,
	       period_us);
	result("sync_to_tpdo2_us", leg[0], n_leg);
	result("tpdo2_to_state_us", leg[1], n_leg);
	result("state_to_client_us", leg[2], n_leg);
	result("sync_to_client_us", leg[3], n_leg);
	for (int i = 0; i < 4; i++)
		free(leg[i]);
	free(syncs);
	free(tp);
	return n_leg > 0 && causality == 0 && c->drops == 0 ? 0 : 1;
}

static int run_listen(const char *iface, unsigned node, unsigned domain, unsigned rig_id,
		      double period_us, const char *csv_path)
{
	struct capture c = {.iface = iface, .node = node};
	c.frames = calloc(FRAMES_MAX, sizeof *c.frames);
	struct state_rec *st = calloc(STATES_MAX, sizeof *st);
	if (c.frames == NULL || st == NULL) {
		fprintf(stderr, "pamcan-latency: out of memory\n");
		return 1;
	}
	int64_t off0 = realtime_offset_ns();
	pthread_t th;
	if (pthread_create(&th, NULL, can_thread, &c) != 0) {
		fprintf(stderr, "pamcan-latency: cannot start the CAN thread\n");
		return 1;
	}
	size_t n_st = 0;
	int rc = collect_states(domain, rig_id, st, &n_st);
	stop = 1;
	pthread_join(th, NULL);
	int64_t off1 = realtime_offset_ns();
	if (rc != 0 || c.rc != 0)
		return 1;
	printf("listen: realtime - monotonic %.6f s, drift over the run %.1f us\n", (double)off0 * 1e-9,
	       (double)(off1 - off0) * 1e-3);
	FILE *csv = NULL;
	if (csv_path != NULL && (csv = fopen(csv_path, "w")) == NULL)
		fprintf(stderr, "pamcan-latency: --csv %s: %s\n", csv_path, strerror(errno));
	rc = analyse(&c, st, n_st, (off0 + off1) / 2, period_us, csv);
	if (csv != NULL)
		fclose(csv);
	free(c.frames);
	free(st);
	return rc;
}

static void usage(FILE *out)
{
	fprintf(out, "usage: pamcan-latency listen|echo|ping -i IFACE [--node N] [--domain D] "
		     "[--rig-id R] [--period-us US] [--count N] [--rate HZ] [--rt PRIO] [--csv FILE]\n");
}

int main(int argc, char **argv)
{
	static const struct option opts[] = {
		{"iface", required_argument, NULL, 'i'}, {"node", required_argument, NULL, 'n'},
		{"domain", required_argument, NULL, 'd'}, {"rig-id", required_argument, NULL, 'r'},
		{"count", required_argument, NULL, 'c'}, {"rate", required_argument, NULL, 'R'},
		{"rt", required_argument, NULL, 'p'}, {"period-us", required_argument, NULL, 'P'},
		{"csv", required_argument, NULL, 'C'}, {"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0},
	};
	const char *iface = "vcan0", *csv_path = NULL;
	unsigned node = 5, domain = 0, rig_id = 1;
	long count = 5000;
	double rate = 1000.0, period_us = 1000.0;
	int prio = 0, o;
	if (argc < 2) {
		usage(stderr);
		return 2;
	}
	const char *mode = argv[1];
	optind = 2;
	while ((o = getopt_long(argc, argv, "i:h", opts, NULL)) != -1) {
		switch (o) {
		case 'i': iface = optarg; break;
		case 'n': node = (unsigned)strtoul(optarg, NULL, 0); break;
		case 'd': domain = (unsigned)strtoul(optarg, NULL, 0); break;
		case 'r': rig_id = (unsigned)strtoul(optarg, NULL, 0); break;
		case 'c': count = strtol(optarg, NULL, 0); break;
		case 'R': rate = strtod(optarg, NULL); break;
		case 'p': prio = atoi(optarg); break;
		case 'P': period_us = strtod(optarg, NULL); break;
		case 'C': csv_path = optarg; break;
		case 'h': usage(stdout); return 0;
		default: usage(stderr); return 2;
		}
	}
	if (node < 1 || node > 127 || count < 1 || count > 10000000 || !(rate >= 1.0 && rate <= 1e5) ||
	    prio < 0 || prio > 99) {
		fprintf(stderr, "pamcan-latency: --node 1..127, --count 1..1e7, --rate 1..1e5 Hz, "
				"--rt 0..99\n");
		return 2;
	}
	struct sigaction sa = {.sa_handler = on_signal};
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	set_rt(prio);
	setvbuf(stdout, NULL, _IOLBF, 0);
	if (strcmp(mode, "listen") == 0)
		return run_listen(iface, node, domain, rig_id, period_us, csv_path);
	if (strcmp(mode, "echo") == 0)
		return run_echo(iface);
	if (strcmp(mode, "ping") == 0)
		return run_ping(iface, count, rate);
	usage(stderr);
	return 2;
}
