/* emu_run.c - the emulator's loop (emu_run.h). One thread: the socket and
 * stdin are polled together, and the poll's timeout is the nearest timer so
 * that heartbeats and the ends of timed faults keep their time.
 */
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include "emu_bus.h"
#include "emu_inject.h"
#include "emu_run.h"
#include "emu_stdin.h"
#include "emu_sync.h"

static volatile sig_atomic_t stop_signal;

static void on_signal(int sig)
{
	stop_signal = sig;
}

void emu_run_signals_install(void)
{
	struct sigaction sa = { .sa_handler = on_signal };
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);
}

/* The nearest of the timers, the end of --duration and (wall fault clock) the
 * next scheduled fault; at most 100 ms ahead. */
static int64_t next_deadline(const struct emu *e, int64_t now)
{
	int64_t d = now + EMU_NS_PER_S / 10;
	int64_t c[] = { e->next_hb_ns, e->silent_until_ns, e->passive_until_ns, e->link_up_ns };
	for (size_t i = 0; i < sizeof c / sizeof c[0]; i++)
		if (c[i] && c[i] < d)
			d = c[i];
	if (e->duration_s > 0) {
		int64_t end = e->start_ns + (int64_t)(e->duration_s * 1e9);
		if (end < d)
			d = end;
	}
	if (e->wall_clock_faults && e->next_sched < e->n_sched) {
		int64_t t = e->start_ns + (int64_t)(e->sched[e->next_sched].t_s * 1e9);
		if (t < d)
			d = t;
	}
	return d;
}

/* One wait and what it brought. 0, or 1 when ppoll fails. */
static int poll_once(struct emu *e, int64_t now)
{
	int64_t d = next_deadline(e, now) - now;
	if (d < 0)
		d = 0;
	struct timespec ts = { .tv_sec = d / EMU_NS_PER_S, .tv_nsec = d % EMU_NS_PER_S };
	struct pollfd p[2] = { { .fd = e->sock.fd, .events = POLLIN },
			       { .fd = STDIN_FILENO, .events = POLLIN } };
	int rc = ppoll(p, e->use_stdin ? 2 : 1, &ts, NULL);
	if (rc < 0 && errno != EINTR) {
		perror("pamrig-emu: ppoll");
		return 1;
	}
	if (rc > 0 && (p[0].revents & (POLLIN | POLLERR)))
		emu_sync_handle_frames(e);
	if (rc > 0 && e->use_stdin && (p[1].revents & (POLLIN | POLLHUP | POLLERR)))
		emu_stdin_read(e);
	emu_inject_schedule_run(e);
	emu_bus_timers(e, emu_mono_ns());
	return 0;
}

static void log_exit(struct emu *e)
{
	emu_log(e, "EXIT syncs=%llu tpdo_pairs=%llu rejected=%llu ignored=%llu nmt=%llu "
		"saturations=%llu plant_errors=%llu tx_drops=%llu tx_errors=%llu faults=%llu "
		"rx_queue_drops=%llu",
		(unsigned long long)e->syncs, (unsigned long long)e->tpdo_pairs,
		(unsigned long long)e->node.c.rejected_total, (unsigned long long)e->node.c.ignored,
		(unsigned long long)e->node.c.nmt, (unsigned long long)e->saturations,
		(unsigned long long)e->plant_errors, (unsigned long long)e->tx_drops,
		(unsigned long long)e->tx_errors, (unsigned long long)e->faults,
		(unsigned long long)e->sock.st.rx_queue_drops);
}

int emu_run(struct emu *e)
{
	e->start_ns = emu_mono_ns();
	emu_log(e, "START iface=%s node=%u fd=%d period=%s sample=%s heartbeat_ms=%lld faults=%d",
		e->cfg.iface, e->cfg.node_id, e->cfg.fd, e->period_s > 0 ? "fixed" : "measured",
		e->sample_at_sync ? "at-sync" : "after-step", (long long)(e->hb_period_ns / 1000000),
		e->n_sched);
	emu_bus_boot(e);
	emu_inject_schedule_run(e);
	while (!e->quit && !stop_signal) {
		int64_t now = emu_mono_ns();
		if (e->duration_s > 0 && now - e->start_ns >= (int64_t)(e->duration_s * 1e9))
			break;
		if (poll_once(e, now))
			return 1;
	}
	if (e->link_up_ns) { /* never leave the interface down */
		char msg[200];
		pam_can_link_set(e->cfg.iface, true, msg, sizeof msg);
	}
	log_exit(e);
	return 0;
}
