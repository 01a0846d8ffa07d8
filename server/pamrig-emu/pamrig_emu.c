/* pamrig_emu.c - pamrig-emu, the rig emulator: a CANopen CiA 401 node on a
 * SocketCAN interface whose digital and analog outputs drive the plant model
 * (libpamplant) and whose inputs report the plant's pressure and position.
 * With it pamhild's rig mode runs without hardware (on vcan, or on a real bus
 * from a second machine). Faults are injected from a schedule (--fault) or
 * from lines on stdin. docs/can.md describes frames, timing and faults.
 *
 * The parts: emu_cli (options), emu_run (the loop), emu_sync (each SYNC),
 * emu_bus (frames out, error counter, timers), emu_inject (faults),
 * emu_stdin (fault lines), emu_trace (the CSV). Not an RT program: one
 * thread, ppoll() on the socket and stdin.
 */
#include <errno.h>
#include <sched.h>
#include <string.h>

#include "emu_cli.h"
#include "emu_run.h"
#include "emu_trace.h"

/* The socket with the ids the node listens to: NMT, SYNC and its two RPDOs. */
static int open_socket(struct emu *e)
{
	char msg[300];
	/* room for a few hundred ms of traffic if the emulator is descheduled */
	struct pam_can_open_opts o = { .iface = e->cfg.iface, .fd_frames = e->cfg.fd,
				       .rcvbuf_bytes = 4 << 20 };
	o.ids[o.n_ids++] = PAM_CO_ID_NMT;
	o.ids[o.n_ids++] = PAM_CO_ID_SYNC;
	o.ids[o.n_ids++] = PAM_CO_FC_RPDO1 + e->map.node_id;
	o.ids[o.n_ids++] = PAM_CO_FC_RPDO2 + e->map.node_id;
	if (pam_can_open(&e->sock, &o, msg, sizeof msg)) {
		fprintf(stderr, "pamrig-emu: %s\n", msg);
		return -1;
	}
	return 0;
}

/* SCHED_FIFO if --rt asked for it; without the right, normal scheduling. */
static void set_rt_priority(const struct emu *e)
{
	if (!e->rt_priority)
		return;
	struct sched_param sp = { .sched_priority = e->rt_priority };
	if (sched_setscheduler(0, SCHED_FIFO, &sp))
		fprintf(stderr, "pamrig-emu: warning: --rt %d: %s (normal scheduling)\n",
			e->rt_priority, strerror(errno));
}

/* The plant, the node and the socket, then the loop. */
static int run_node(struct emu *e)
{
	struct pam_error err;
	if (pam_plant_create(&e->params, NULL, &e->plant, &err)) {
		fprintf(stderr, "pamrig-emu: plant: %s\n", err.msg);
		return 1;
	}
	pam_rig_node_init(&e->node, &e->map);
	int rc = 1;
	if (open_socket(e) == 0) {
		emu_run_signals_install();
		set_rt_priority(e);
		rc = emu_run(e);
		pam_can_close(&e->sock);
	}
	pam_plant_destroy(e->plant);
	return rc;
}

int main(int argc, char **argv)
{
	static struct emu emu; /* large: keep it off the stack */
	struct emu *e = &emu;
	struct emu_cli cli;
	int rc = emu_cli_parse(e, &cli, argc, argv);
	if (rc >= 0)
		return rc;
	if (cli.log_path && !(e->log = fopen(cli.log_path, "w"))) {
		fprintf(stderr, "pamrig-emu: --log %s: %s\n", cli.log_path, strerror(errno));
		return 1;
	}
	rc = 1;
	if (!cli.trace_path || emu_trace_open(e, cli.trace_path) == 0) {
		rc = run_node(e);
		emu_trace_close(e);
	}
	if (e->log != stderr)
		fclose(e->log);
	return rc;
}
