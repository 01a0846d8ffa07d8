/* pamrig_emu.c - pamrig-emu, the rig emulator: a CANopen CiA 401 node on a
 * SocketCAN interface whose digital and analog outputs drive the plant model
 * (libpamplant) and whose inputs report the plant's pressure and position.
 * With it pamhild's rig mode runs without hardware (on vcan, or on a real bus
 * from a second machine). Faults are injected from a schedule (--fault) or
 * from lines on stdin. docs/can.md describes frames, timing and faults.
 *
 * Each SYNC (CiA 301 synchronous PDOs): apply the RPDOs received before it,
 * step the plant by one period, answer with TPDO1 + TPDO2 (or sample first
 * with --sample at-sync, as a real node does). Heartbeats run on their own
 * timer. Not an RT program: one thread, ppoll() on the socket and stdin.
 */
#include <errno.h>
#include <getopt.h>
#include <ini.h>
#include <math.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "can_config.h"
#include "canopen401.h"
#include "emu_faults.h"
#include "pam_plant.h"
#include "rig_node.h"
#include "socketcan.h"

#define SCHEDULE_MAX 64
#define NS 1000000000LL

struct emu {
	struct pam_can_config cfg;
	struct pam_co_map map;
	struct pam_params params;
	struct pam_plant *plant;
	struct pam_rig_node node;
	struct pam_can_socket sock;
	/* options */
	double period_s;        /* plant step per SYNC; 0: measured */
	bool sample_at_sync;    /* TPDO = state at the SYNC (before the step) */
	int64_t hb_period_ns;
	bool wall_clock_faults;
	bool use_stdin;
	double duration_s;      /* 0: run until quit / SIGTERM */
	int rt_priority;        /* SCHED_FIFO priority, 0: normal scheduling */
	int verbose;
	FILE *log, *trace;
	/* fault schedule, in order of time */
	struct pam_emu_fault sched[SCHEDULE_MAX];
	char sched_text[SCHEDULE_MAX][96];
	int n_sched, next_sched;
	/* active faults */
	bool valve_stuck;
	struct pam_co_outputs stuck_out;
	double bias[2];
	bool sensor_stuck[2];
	double stuck_reading[2];
	double leak_m2, load_kg;
	bool hb_stopped, pdo_stopped, silent;
	int64_t silent_until_ns, passive_until_ns, link_up_ns;
	int tec;
	/* time and counters */
	int64_t start_ns, last_sync_ns, next_hb_ns;
	double t_plant;
	uint64_t syncs, tpdo_pairs, saturations, plant_errors, tx_drops, tx_errors, faults;
	struct pam_co_outputs last_out;
	bool have_out;
	bool quit;
	char line[512];
	size_t line_len;
};

static volatile sig_atomic_t stop_signal;

static void on_signal(int sig)
{
	stop_signal = sig;
}

static int64_t mono_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * NS + ts.tv_nsec;
}

static void logf_(struct emu *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void logf_(struct emu *e, const char *fmt, ...)
{
	va_list ap;
	fprintf(e->log, "EMU %lld t=%.4f ", (long long)mono_ns(), e->t_plant);
	va_start(ap, fmt);
	vfprintf(e->log, fmt, ap);
	va_end(ap);
	fputc('\n', e->log);
	fflush(e->log);
}

static const char *valve_name(int v)
{
	static const char *const n[] = { "exhaust", "hold", "fill", "proportional" };
	return v >= 0 && v < 4 ? n[v] : "invalid";
}

static void send_frame(struct emu *e, const struct canfd_frame *f)
{
	int rc = pam_can_send(&e->sock, f, e->cfg.fd && !(f->can_id & CAN_ERR_FLAG));
	if (rc == 1)
		e->tx_drops++;
	else if (rc < 0)
		e->tx_errors++;
}

static void send_error_frame(struct emu *e, canid_t classes, uint8_t ctrl)
{
	struct canfd_frame f;
	memset(&f, 0, sizeof f);
	f.can_id = CAN_ERR_FLAG | classes | CAN_ERR_CNT;
	f.len = CAN_ERR_DLC;
	f.data[1] = ctrl;
	f.data[6] = (uint8_t)(e->tec > 255 ? 255 : e->tec);
	send_frame(e, &f);
}

static void boot(struct emu *e)
{
	struct canfd_frame f;
	pam_rig_node_boot(&e->node, &f);
	send_frame(e, &f);
	e->next_hb_ns = mono_ns() + e->hb_period_ns;
	logf_(e, "BOOT node=%u state=%s", e->cfg.node_id, pam_co_state_name(e->node.state));
}

/* ---- faults ---- */

static void send_garbage(struct emu *e)
{
	struct canfd_frame f;
	canid_t n = e->map.node_id;
	memset(&f, 0, sizeof f);
	f.can_id = 0x123; /* no id of the connection set */
	f.len = 1;
	send_frame(e, &f);
	memset(&f, 0, sizeof f);
	f.can_id = PAM_CO_FC_TPDO2 + n; /* short */
	f.len = 3;
	send_frame(e, &f);
	memset(&f, 0, sizeof f);
	f.can_id = PAM_CO_FC_TPDO2 + n; /* pressure raw 32767: beyond any default span */
	f.len = (uint8_t)(2 * e->map.ai_channels);
	f.data[2 * e->map.pressure_channel] = 0xFF;
	f.data[2 * e->map.pressure_channel + 1] = 0x7F;
	send_frame(e, &f);
	memset(&f, 0, sizeof f);
	f.can_id = PAM_CO_FC_HEARTBEAT + n; /* no NMT state */
	f.len = 1;
	f.data[0] = 0x03;
	send_frame(e, &f);
	memset(&f, 0, sizeof f);
	f.can_id = (PAM_CO_FC_TPDO1 + n) | CAN_RTR_FLAG;
	send_frame(e, &f);
}

static void error_burst(struct emu *e, int count)
{
	for (int i = 0; i < count && !e->silent; i++) {
		int before = e->tec;
		e->tec += 8; /* a transmit error (CAN 2.0: TEC += 8) */
		struct canfd_frame f;
		memset(&f, 0, sizeof f);
		f.can_id = CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_BUSERROR | CAN_ERR_CNT;
		f.len = CAN_ERR_DLC;
		f.data[2] = CAN_ERR_PROT_BIT0 | CAN_ERR_PROT_TX;
		f.data[6] = (uint8_t)(e->tec > 255 ? 255 : e->tec);
		send_frame(e, &f);
		if (before < CAN_ERROR_WARNING_THRESHOLD && e->tec >= CAN_ERROR_WARNING_THRESHOLD)
			send_error_frame(e, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING);
		if (before < CAN_ERROR_PASSIVE_THRESHOLD && e->tec >= CAN_ERROR_PASSIVE_THRESHOLD)
			send_error_frame(e, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
		if (e->tec >= 256) { /* bus off; the controller restarts after 100 ms */
			send_error_frame(e, CAN_ERR_BUSOFF, 0);
			e->silent = true;
			e->silent_until_ns = mono_ns() + NS / 10;
			logf_(e, "BUS_OFF tec=%d", e->tec);
		}
	}
}

/* A successful transmission lowers TEC by one (CAN 2.0); report the state
 * changes a controller reports on the way down. */
static void tec_recover(struct emu *e)
{
	if (e->tec <= 0 || e->passive_until_ns) /* error-passive fault: held for its time */
		return;
	int before = e->tec--;
	if (before >= CAN_ERROR_PASSIVE_THRESHOLD && e->tec < CAN_ERROR_PASSIVE_THRESHOLD) {
		send_error_frame(e, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING);
		logf_(e, "ERROR_WARNING tec=%d (down from passive)", e->tec);
	}
	if (before >= CAN_ERROR_WARNING_THRESHOLD && e->tec < CAN_ERROR_WARNING_THRESHOLD) {
		send_error_frame(e, CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE);
		logf_(e, "ERROR_ACTIVE tec=%d", e->tec);
	}
}

static double sensor_reading(struct emu *e, int ch, double raw_value)
{
	if (e->sensor_stuck[ch])
		return e->stuck_reading[ch];
	return raw_value + e->bias[ch];
}

static void current_readings(struct emu *e, double *p_sensor, double *x_sensor)
{
	const struct pam_state *s = pam_plant_state(e->plant);
	*p_sensor = sensor_reading(e, PAM_EMU_CH_PRESSURE, pam_can_pressure_from_abs_Pa(&e->cfg, s->p_Pa));
	*x_sensor = sensor_reading(e, PAM_EMU_CH_POSITION,
				   pam_can_position_from_contraction_m(&e->cfg, s->x_m));
}

static void apply_fault(struct emu *e, const struct pam_emu_fault *f, const char *text)
{
	char msg[200];
	int64_t now = mono_ns();
	e->faults++;
	logf_(e, "FAULT %s", text);
	switch (f->kind) {
	case PAM_EMU_VALVE_STUCK:
		e->valve_stuck = true;
		e->stuck_out = e->have_out ? e->last_out
					   : (struct pam_co_outputs){ .valve = PAM_CO_VALVE_HOLD };
		break;
	case PAM_EMU_SENSOR_BIAS:
		e->bias[f->channel] = f->value;
		break;
	case PAM_EMU_SENSOR_STUCK: {
		double p, x;
		e->sensor_stuck[f->channel] = false;
		current_readings(e, &p, &x);
		e->stuck_reading[f->channel] = f->channel == PAM_EMU_CH_PRESSURE ? p : x;
		e->sensor_stuck[f->channel] = true;
		break;
	}
	case PAM_EMU_LEAK: e->leak_m2 = f->value; break;
	case PAM_EMU_LOAD: e->load_kg = f->value; break;
	case PAM_EMU_LOAD_SEPARATION: e->load_kg = 0.0; break;
	case PAM_EMU_CLEAR:
		e->valve_stuck = false;
		e->bias[0] = e->bias[1] = 0.0;
		e->sensor_stuck[0] = e->sensor_stuck[1] = false;
		e->leak_m2 = 0.0;
		e->hb_stopped = e->pdo_stopped = false;
		break;
	case PAM_EMU_HEARTBEAT_STOP: e->hb_stopped = true; break;
	case PAM_EMU_HEARTBEAT_RESUME:
		e->hb_stopped = false;
		e->next_hb_ns = now; /* at once: the master sees the node again */
		break;
	case PAM_EMU_PDO_STOP: e->pdo_stopped = true; break;
	case PAM_EMU_PDO_RESUME: e->pdo_stopped = false; break;
	case PAM_EMU_BUS_OFF:
		send_error_frame(e, CAN_ERR_BUSOFF, 0);
		e->silent = true;
		e->silent_until_ns = now + (int64_t)(f->value * 1e9);
		break;
	case PAM_EMU_ERROR_PASSIVE:
		e->tec = 136;
		send_error_frame(e, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
		e->passive_until_ns = now + (int64_t)(f->value * 1e9);
		break;
	case PAM_EMU_ERROR_BURST: error_burst(e, (int)f->value); break;
	case PAM_EMU_LINK_DOWN:
		if (pam_can_link_set(e->cfg.iface, false, msg, sizeof msg))
			logf_(e, "LINK_ERROR %s", msg);
		else
			e->link_up_ns = now + (int64_t)(f->value * 1e9);
		break;
	case PAM_EMU_RESET:
		pam_rig_node_set_state(&e->node, PAM_CO_STATE_BOOTUP);
		boot(e);
		break;
	case PAM_EMU_PREOP: pam_rig_node_set_state(&e->node, PAM_CO_STATE_PREOP); break;
	case PAM_EMU_EMCY: {
		struct pam_co_emcy em = { .code = (uint16_t)f->value,
					  .error_register = f->value ? 0x01 : 0x00 };
		struct canfd_frame fr;
		pam_co_encode_emcy(&e->map, &fr, &em);
		send_frame(e, &fr);
		break;
	}
	case PAM_EMU_GARBAGE: send_garbage(e); break;
	case PAM_EMU_QUIT: e->quit = true; break;
	}
}

static double fault_clock(const struct emu *e)
{
	return e->wall_clock_faults ? (double)(mono_ns() - e->start_ns) * 1e-9 : e->t_plant;
}

static void run_schedule(struct emu *e)
{
	double now = fault_clock(e);
	while (e->next_sched < e->n_sched && e->sched[e->next_sched].t_s <= now + 1e-12) {
		apply_fault(e, &e->sched[e->next_sched], e->sched_text[e->next_sched]);
		e->next_sched++;
	}
}

static int schedule_add(struct emu *e, const struct pam_emu_fault *f, const char *text)
{
	if (e->n_sched >= SCHEDULE_MAX)
		return -1;
	int i = e->n_sched++;
	/* keep the schedule sorted; equal times stay in the given order */
	while (i > e->next_sched && e->sched[i - 1].t_s > f->t_s) {
		e->sched[i] = e->sched[i - 1];
		memcpy(e->sched_text[i], e->sched_text[i - 1], sizeof e->sched_text[i]);
		i--;
	}
	e->sched[i] = *f;
	snprintf(e->sched_text[i], sizeof e->sched_text[i], "%s", text);
	return 0;
}

static void handle_stdin_line(struct emu *e, const char *line)
{
	struct pam_emu_fault f;
	char msg[200];
	const char *p = line;
	while (*p == ' ' || *p == '\t')
		p++;
	if (*p == '\0' || *p == '#')
		return;
	if (pam_emu_fault_parse(p, &f, msg, sizeof msg)) {
		logf_(e, "STDIN_ERROR %s", msg);
		return;
	}
	if (f.timed && schedule_add(e, &f, p))
		logf_(e, "STDIN_ERROR schedule full (%d faults)", SCHEDULE_MAX);
	else if (!f.timed)
		apply_fault(e, &f, p);
}

static void read_stdin(struct emu *e)
{
	char buf[256];
	ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
	if (n <= 0) {
		if (n == 0 || (errno != EINTR && errno != EAGAIN))
			e->use_stdin = false; /* EOF: faults from the schedule only */
		return;
	}
	for (ssize_t i = 0; i < n; i++) {
		if (buf[i] == '\n' || e->line_len == sizeof e->line - 1) {
			e->line[e->line_len] = '\0';
			handle_stdin_line(e, e->line);
			e->line_len = 0;
		} else {
			e->line[e->line_len++] = buf[i];
		}
	}
}

/* ---- the SYNC: outputs in, plant step, inputs out ---- */

static void send_tpdos(struct emu *e)
{
	if (!pam_rig_node_operational(&e->node) || e->pdo_stopped || e->silent)
		return;
	const struct pam_state *s = pam_plant_state(e->plant);
	struct pam_co_inputs in = { 0 };
	current_readings(e, &in.pressure_Pa, &in.position_m);
	in.lower_stop = s->contact == PAM_CONTACT_LOWER;
	in.upper_stop = s->contact == PAM_CONTACT_UPPER;
	in.damper = e->node.applied.damper;
	struct canfd_frame t1, t2;
	int sat = pam_rig_node_tpdos(&e->node, &in, &t1, &t2);
	if (sat && e->saturations++ % 1000 == 0)
		logf_(e, "SATURATED p_sensor=%g x_sensor=%g (count %llu)", in.pressure_Pa,
		      in.position_m, (unsigned long long)e->saturations);
	send_frame(e, &t1);
	send_frame(e, &t2);
	e->tpdo_pairs++;
	tec_recover(e);
}

static void on_sync(struct emu *e, int64_t now)
{
	double dt = e->period_s;
	if (dt <= 0) { /* measured: the master's period, clamped to the plant's range */
		dt = e->last_sync_ns ? (double)(now - e->last_sync_ns) * 1e-9 : 1e-3;
		dt = dt < 1e-5 ? 1e-5 : dt > 0.1 ? 0.1 : dt;
	}
	e->last_sync_ns = now;
	e->syncs++;
	run_schedule(e);
	struct pam_co_outputs out = *pam_rig_node_apply(&e->node);
	if (e->valve_stuck) {
		out.valve = e->stuck_out.valve;
		out.u = e->stuck_out.u;
	}
	bool changed = !e->have_out || out.valve != e->last_out.valve ||
		       out.damper != e->last_out.damper;
	if (changed || (e->verbose && out.u != e->last_out.u))
		logf_(e, "APPLY valve=%s u=%.4f damper=%d%s", valve_name(out.valve), out.u,
		      out.damper, e->valve_stuck ? " (stuck)" : "");
	e->last_out = out;
	e->have_out = true;
	if (e->sample_at_sync)
		send_tpdos(e);
	struct pam_inputs in;
	struct pam_error err;
	pam_inputs_default(&e->params, &in);
	in.valve = (enum pam_valve_mode)out.valve;
	in.valve_u = out.u;
	in.damper_engaged = out.damper;
	in.load_kg = e->load_kg;
	in.leak_area_m2 = e->leak_m2;
	if (pam_plant_step(e->plant, &in, dt, &err)) {
		if (e->plant_errors++ < 10)
			logf_(e, "PLANT_ERROR %s", err.msg);
	}
	e->t_plant = pam_plant_state(e->plant)->t_s;
	if (!e->sample_at_sync)
		send_tpdos(e);
	if (e->trace) {
		struct pam_outputs o;
		pam_plant_outputs(e->plant, &o);
		fprintf(e->trace, "%.6f,%lld,%d,%.6f,%d,%.9f,%.9f,%.3f,%.9f\n", o.t_s,
			(long long)now, out.valve, out.u, out.damper, o.x_m, o.v_m_s, o.p_Pa,
			o.arm_position_m);
	}
}

static void handle_frames(struct emu *e)
{
	for (int b = 0; b < 64; b++) {
		int n = pam_can_recv_batch(&e->sock);
		if (n == -ENETDOWN) {
			logf_(e, "LINK down (ENETDOWN)");
			continue;
		}
		if (n <= 0)
			return;
		int64_t now = mono_ns();
		for (int i = 0; i < n; i++) {
			enum pam_rig_node_event ev = pam_rig_node_handle(&e->node, &e->sock.rx[i]);
			switch (ev) {
			case PAM_NODE_EV_SYNC:
				on_sync(e, now);
				break;
			case PAM_NODE_EV_RESET:
				logf_(e, "NMT reset");
				boot(e);
				break;
			case PAM_NODE_EV_STATE:
				logf_(e, "NMT state=%s", pam_co_state_name(e->node.state));
				e->next_hb_ns = now; /* report the new state at once */
				break;
			case PAM_NODE_EV_REJECT: {
				struct pam_co_emcy em;
				struct canfd_frame f;
				logf_(e, "REJECT %s frame id=0x%03X", pam_co_reject_name(e->node.last_reject),
				      e->sock.rx[i].can_id & CAN_SFF_MASK);
				pam_rig_node_reject_emcy(&e->node, &em);
				pam_co_encode_emcy(&e->map, &f, &em);
				if (!e->silent)
					send_frame(e, &f);
				break;
			}
			default:
				break;
			}
		}
		if (n < PAM_CAN_RX_BATCH)
			return;
	}
}

static void timers(struct emu *e, int64_t now)
{
	char msg[200];
	if (e->silent && e->silent_until_ns && now >= e->silent_until_ns) {
		e->silent = false;
		e->silent_until_ns = 0;
		e->tec = 0;
		send_error_frame(e, CAN_ERR_RESTARTED, 0);
		logf_(e, "RESTARTED (bus-off over)");
		e->next_hb_ns = now;
	}
	if (e->passive_until_ns && now >= e->passive_until_ns) {
		e->passive_until_ns = 0;
		e->tec = 0;
		send_error_frame(e, CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE);
		logf_(e, "ERROR_ACTIVE (error-passive over)");
	}
	if (e->link_up_ns && now >= e->link_up_ns) {
		e->link_up_ns = 0;
		if (pam_can_link_set(e->cfg.iface, true, msg, sizeof msg))
			logf_(e, "LINK_ERROR %s", msg);
		else
			logf_(e, "LINK up");
		e->next_hb_ns = now;
	}
	if (now >= e->next_hb_ns) {
		if (!e->hb_stopped && !e->silent && e->node.state != PAM_CO_STATE_BOOTUP) {
			struct canfd_frame f;
			pam_rig_node_heartbeat(&e->node, &f);
			send_frame(e, &f);
		}
		e->next_hb_ns += e->hb_period_ns;
		if (e->next_hb_ns < now)
			e->next_hb_ns = now + e->hb_period_ns;
	}
}

static int64_t next_deadline(const struct emu *e, int64_t now)
{
	int64_t d = now + NS / 10;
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

static int run(struct emu *e)
{
	e->start_ns = mono_ns();
	logf_(e, "START iface=%s node=%u fd=%d period=%s sample=%s heartbeat_ms=%lld faults=%d",
	      e->cfg.iface, e->cfg.node_id, e->cfg.fd, e->period_s > 0 ? "fixed" : "measured",
	      e->sample_at_sync ? "at-sync" : "after-step", (long long)(e->hb_period_ns / 1000000),
	      e->n_sched);
	boot(e);
	run_schedule(e);
	while (!e->quit && !stop_signal) {
		int64_t now = mono_ns();
		if (e->duration_s > 0 && now - e->start_ns >= (int64_t)(e->duration_s * 1e9))
			break;
		int64_t d = next_deadline(e, now) - now;
		if (d < 0)
			d = 0;
		struct timespec ts = { .tv_sec = d / NS, .tv_nsec = d % NS };
		struct pollfd p[2] = { { .fd = e->sock.fd, .events = POLLIN },
				       { .fd = STDIN_FILENO, .events = POLLIN } };
		int rc = ppoll(p, e->use_stdin ? 2 : 1, &ts, NULL);
		if (rc < 0 && errno != EINTR) {
			perror("pamrig-emu: ppoll");
			return 1;
		}
		if (rc > 0 && (p[0].revents & (POLLIN | POLLERR)))
			handle_frames(e);
		if (rc > 0 && e->use_stdin && (p[1].revents & (POLLIN | POLLHUP | POLLERR)))
			read_stdin(e);
		run_schedule(e);
		timers(e, mono_ns());
	}
	if (e->link_up_ns) { /* never leave the interface down */
		char msg[200];
		pam_can_link_set(e->cfg.iface, true, msg, sizeof msg);
	}
	logf_(e, "EXIT syncs=%llu tpdo_pairs=%llu rejected=%llu ignored=%llu nmt=%llu "
	      "saturations=%llu plant_errors=%llu tx_drops=%llu tx_errors=%llu faults=%llu "
	      "rx_queue_drops=%llu",
	      (unsigned long long)e->syncs, (unsigned long long)e->tpdo_pairs,
	      (unsigned long long)e->node.c.rejected_total, (unsigned long long)e->node.c.ignored,
	      (unsigned long long)e->node.c.nmt, (unsigned long long)e->saturations,
	      (unsigned long long)e->plant_errors, (unsigned long long)e->tx_drops,
	      (unsigned long long)e->tx_errors, (unsigned long long)e->faults,
	      (unsigned long long)e->sock.st.rx_queue_drops);
	return 0;
}

/* ---- command line ---- */

static void usage(FILE *out)
{
	fprintf(out,
		"usage: pamrig-emu [options]\n"
		"A CANopen CiA 401 node (the rig) whose outputs drive the PAM plant model and\n"
		"whose inputs report its pressure and position. docs/can.md has the frames.\n\n"
		"  -i, --iface IFACE        CAN interface (default: [can] iface, else vcan0)\n"
		"  -c, --config FILE        INI file: [can] keys as for pamhild, [plant] parameters\n"
		"      --can KEY=VALUE      set one [can] key (repeatable; see --describe-can)\n"
		"      --set NAME=VALUE     set one plant parameter, as pamsim --set (repeatable)\n"
		"      --period-ms MS       plant time per SYNC (default 1), or 'measured': the\n"
		"                           time between SYNCs, clamped to 0.01..100 ms\n"
		"      --sample WHEN        after-step (default: the TPDO answering SYNC k carries\n"
		"                           the state at SYNC k+1, as sim mode publishes it) or\n"
		"                           at-sync (the state at SYNC k, as a real node samples)\n"
		"      --heartbeat-ms MS    producer heartbeat (default: [can] heartbeat_period_ms)\n"
		"      --fault T:KIND[:ARG] inject KIND at T s (repeatable); stdin lines take the\n"
		"                           same form, or KIND[:ARG] for at once\n"
		"      --fault-clock CLOCK  plant (default: plant time, advanced by SYNC) or wall\n"
		"                           (seconds since start)\n"
		"      --no-stdin           do not read fault lines from stdin\n"
		"      --duration S         exit after S seconds (default: on quit, SIGINT, SIGTERM)\n"
		"      --log FILE           event log (default stderr): 'EMU <monotonic ns> t=<plant s> EVENT'\n"
		"      --trace FILE         CSV per SYNC: t_s,mono_ns,valve,u,damper,x_m,v_m_s,p_Pa,arm_m\n"
		"      --rt PRIO            run SCHED_FIFO at PRIO (1..99), as a real node answers\n"
		"                           in time; default: normal scheduling\n"
		"  -v, --verbose            log every proportional set point change\n"
		"      --describe-can       list the [can] keys and exit\n"
		"  -h, --help               this text\n\n"
		"faults (T = fault clock seconds):\n");
	pam_emu_fault_describe(out);
}

struct ini_ctx {
	struct emu *e;
	char msg[300];
	int failed;
};

static int on_ini(void *user, const char *section, const char *key, const char *value)
{
	struct ini_ctx *c = user;
	char msg[240];
	if (!strcmp(section, "can")) {
		if (pam_can_config_set(&c->e->cfg, key, value, msg, sizeof msg)) {
			snprintf(c->msg, sizeof c->msg, "%s", msg);
			c->failed = 1;
			return 0;
		}
	} else if (!strcmp(section, "plant")) {
		struct pam_error err;
		if (pam_params_set(&c->e->params, key, value, &err)) {
			snprintf(c->msg, sizeof c->msg, "[plant] %s", err.msg);
			c->failed = 1;
			return 0;
		}
	} /* other sections belong to pamhild */
	return 1;
}

static int split_kv(const char *arg, char *key, size_t klen, const char **value)
{
	const char *eq = strchr(arg, '=');
	if (!eq || eq == arg || (size_t)(eq - arg) >= klen)
		return -1;
	memcpy(key, arg, (size_t)(eq - arg));
	key[eq - arg] = '\0';
	*value = eq + 1;
	return 0;
}

enum { OPT_CAN = 256, OPT_SET, OPT_PERIOD, OPT_SAMPLE, OPT_HB, OPT_FAULT, OPT_CLOCK,
       OPT_NO_STDIN, OPT_DURATION, OPT_LOG, OPT_TRACE, OPT_DESCRIBE, OPT_RT };

int main(int argc, char **argv)
{
	static struct emu emu; /* large: keep it off the stack */
	struct emu *e = &emu;
	char msg[300], key[64];
	const char *iface = NULL, *log_path = NULL, *trace_path = NULL, *value;
	int hb_ms = -1;
	struct pam_error err;

	pam_can_config_default(&e->cfg);
	snprintf(e->cfg.iface, sizeof e->cfg.iface, "vcan0");
	pam_params_table5(&e->params);
	e->period_s = 1e-3;
	e->use_stdin = true;
	e->log = stderr;

	static const struct option longopts[] = {
		{ "iface", required_argument, NULL, 'i' },
		{ "config", required_argument, NULL, 'c' },
		{ "can", required_argument, NULL, OPT_CAN },
		{ "set", required_argument, NULL, OPT_SET },
		{ "period-ms", required_argument, NULL, OPT_PERIOD },
		{ "sample", required_argument, NULL, OPT_SAMPLE },
		{ "heartbeat-ms", required_argument, NULL, OPT_HB },
		{ "fault", required_argument, NULL, OPT_FAULT },
		{ "fault-clock", required_argument, NULL, OPT_CLOCK },
		{ "no-stdin", no_argument, NULL, OPT_NO_STDIN },
		{ "duration", required_argument, NULL, OPT_DURATION },
		{ "log", required_argument, NULL, OPT_LOG },
		{ "trace", required_argument, NULL, OPT_TRACE },
		{ "rt", required_argument, NULL, OPT_RT },
		{ "verbose", no_argument, NULL, 'v' },
		{ "describe-can", no_argument, NULL, OPT_DESCRIBE },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	int opt;
	while ((opt = getopt_long(argc, argv, "i:c:vh", longopts, NULL)) != -1) {
		char *end;
		switch (opt) {
		case 'i': iface = optarg; break;
		case 'c': {
			struct ini_ctx c = { .e = e };
			int rc = ini_parse(optarg, on_ini, &c);
			if (rc < 0) {
				fprintf(stderr, "pamrig-emu: --config %s: cannot read it\n", optarg);
				return 2;
			}
			if (c.failed || rc > 0) {
				fprintf(stderr, "pamrig-emu: --config %s: %s\n", optarg,
					c.failed ? c.msg : "INI syntax error");
				return 2;
			}
			break;
		}
		case OPT_CAN:
			if (split_kv(optarg, key, sizeof key, &value)) {
				fprintf(stderr, "pamrig-emu: --can %s: expected KEY=VALUE\n", optarg);
				return 2;
			}
			if (pam_can_config_set(&e->cfg, key, value, msg, sizeof msg)) {
				fprintf(stderr, "pamrig-emu: --can: %s\n", msg);
				return 2;
			}
			break;
		case OPT_SET:
			if (split_kv(optarg, key, sizeof key, &value)) {
				fprintf(stderr, "pamrig-emu: --set %s: expected NAME=VALUE\n", optarg);
				return 2;
			}
			if (pam_params_set(&e->params, key, value, &err)) {
				fprintf(stderr, "pamrig-emu: --set: %s\n", err.msg);
				return 2;
			}
			break;
		case OPT_PERIOD:
			if (!strcmp(optarg, "measured")) {
				e->period_s = 0;
				break;
			}
			e->period_s = strtod(optarg, &end) * 1e-3;
			if (end == optarg || *end || !(e->period_s >= 1e-5 && e->period_s <= 0.1)) {
				fprintf(stderr, "pamrig-emu: --period-ms %s: must be 0.01..100 or 'measured'\n",
					optarg);
				return 2;
			}
			break;
		case OPT_SAMPLE:
			if (!strcmp(optarg, "at-sync"))
				e->sample_at_sync = true;
			else if (!strcmp(optarg, "after-step"))
				e->sample_at_sync = false;
			else {
				fprintf(stderr, "pamrig-emu: --sample %s: must be after-step or at-sync\n",
					optarg);
				return 2;
			}
			break;
		case OPT_HB:
			hb_ms = (int)strtol(optarg, &end, 10);
			if (end == optarg || *end || hb_ms < 1 || hb_ms > 10000) {
				fprintf(stderr, "pamrig-emu: --heartbeat-ms %s: must be 1..10000\n", optarg);
				return 2;
			}
			break;
		case OPT_FAULT: {
			struct pam_emu_fault f;
			if (pam_emu_fault_parse(optarg, &f, msg, sizeof msg)) {
				fprintf(stderr, "pamrig-emu: --fault: %s\n", msg);
				return 2;
			}
			if (!f.timed) {
				fprintf(stderr, "pamrig-emu: --fault %s: needs a time, T:%s\n", optarg,
					optarg);
				return 2;
			}
			if (schedule_add(e, &f, optarg)) {
				fprintf(stderr, "pamrig-emu: --fault: at most %d faults\n", SCHEDULE_MAX);
				return 2;
			}
			break;
		}
		case OPT_CLOCK:
			if (!strcmp(optarg, "wall"))
				e->wall_clock_faults = true;
			else if (!strcmp(optarg, "plant"))
				e->wall_clock_faults = false;
			else {
				fprintf(stderr, "pamrig-emu: --fault-clock %s: must be plant or wall\n",
					optarg);
				return 2;
			}
			break;
		case OPT_NO_STDIN: e->use_stdin = false; break;
		case OPT_DURATION:
			e->duration_s = strtod(optarg, &end);
			if (end == optarg || *end || !(e->duration_s > 0 && e->duration_s <= 1e6)) {
				fprintf(stderr, "pamrig-emu: --duration %s: must be > 0 s\n", optarg);
				return 2;
			}
			break;
		case OPT_RT:
			e->rt_priority = (int)strtol(optarg, &end, 10);
			if (end == optarg || *end || e->rt_priority < 1 || e->rt_priority > 99) {
				fprintf(stderr, "pamrig-emu: --rt %s: must be 1..99\n", optarg);
				return 2;
			}
			break;
		case OPT_LOG: log_path = optarg; break;
		case OPT_TRACE: trace_path = optarg; break;
		case 'v': e->verbose++; break;
		case OPT_DESCRIBE: pam_can_config_describe(stdout); return 0;
		case 'h': usage(stdout); return 0;
		default: usage(stderr); return 2;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "pamrig-emu: unexpected argument \"%s\" (see --help)\n", argv[optind]);
		return 2;
	}
	if (iface && pam_can_config_set(&e->cfg, "iface", iface, msg, sizeof msg)) {
		fprintf(stderr, "pamrig-emu: --iface: %s\n", msg);
		return 2;
	}
	if (pam_can_config_validate(&e->cfg, msg, sizeof msg)) {
		fprintf(stderr, "pamrig-emu: %s\n", msg);
		return 2;
	}
	if (pam_params_validate(&e->params, &err)) {
		fprintf(stderr, "pamrig-emu: [plant] %s\n", err.msg);
		return 2;
	}
	if (fabs(e->params.pneu.p_atm_Pa - e->cfg.p_atm_Pa) > 1.0 &&
	    e->cfg.pressure.reference == PAM_CAN_GAUGE)
		fprintf(stderr, "pamrig-emu: warning: plant p_A = %g Pa but [can] p_atm = %g Pa: "
			"gauge readings will be offset\n", e->params.pneu.p_atm_Pa, e->cfg.p_atm_Pa);
	e->hb_period_ns = (int64_t)(hb_ms > 0 ? (unsigned)hb_ms : e->cfg.heartbeat_period_ms) * 1000000;
	e->load_kg = e->params.manip.load_kg;
	pam_can_config_to_map(&e->cfg, &e->map);

	int rc = 1;
	if (log_path && !(e->log = fopen(log_path, "w"))) {
		fprintf(stderr, "pamrig-emu: --log %s: %s\n", log_path, strerror(errno));
		return 1;
	}
	if (trace_path) {
		if (!(e->trace = fopen(trace_path, "w"))) {
			fprintf(stderr, "pamrig-emu: --trace %s: %s\n", trace_path, strerror(errno));
			goto out_close_log;
		}
		fprintf(e->trace, "t_s,mono_ns,valve,u,damper,x_m,v_m_s,p_Pa,arm_m\n");
	}
	if (pam_plant_create(&e->params, NULL, &e->plant, &err)) {
		fprintf(stderr, "pamrig-emu: plant: %s\n", err.msg);
		goto out_close_trace;
	}
	pam_rig_node_init(&e->node, &e->map);
	/* room for a few hundred ms of traffic if the emulator is descheduled */
	struct pam_can_open_opts o = { .iface = e->cfg.iface, .fd_frames = e->cfg.fd,
				       .rcvbuf_bytes = 4 << 20 };
	o.ids[o.n_ids++] = PAM_CO_ID_NMT;
	o.ids[o.n_ids++] = PAM_CO_ID_SYNC;
	o.ids[o.n_ids++] = PAM_CO_FC_RPDO1 + e->map.node_id;
	o.ids[o.n_ids++] = PAM_CO_FC_RPDO2 + e->map.node_id;
	if (pam_can_open(&e->sock, &o, msg, sizeof msg)) {
		fprintf(stderr, "pamrig-emu: %s\n", msg);
		goto out_destroy_plant;
	}
	struct sigaction sa = { .sa_handler = on_signal };
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);

	if (e->rt_priority) {
		struct sched_param sp = { .sched_priority = e->rt_priority };
		if (sched_setscheduler(0, SCHED_FIFO, &sp))
			fprintf(stderr, "pamrig-emu: warning: --rt %d: %s (normal scheduling)\n",
				e->rt_priority, strerror(errno));
	}
	rc = run(e);

	pam_can_close(&e->sock);
out_destroy_plant:
	pam_plant_destroy(e->plant);
out_close_trace:
	if (e->trace)
		fclose(e->trace);
out_close_log:
	if (e->log != stderr)
		fclose(e->log);
	return rc;
}
