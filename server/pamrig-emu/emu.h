/* emu.h - the state of pamrig-emu, the rig emulator, shared by its parts:
 * the command line (emu_cli), the CAN side of the node (emu_bus), fault
 * injection (emu_inject), the SYNC handler (emu_sync), the stdin reader
 * (emu_stdin), the trace (emu_trace) and the poll loop (emu_run). One
 * emulator per process, one thread: no part locks anything.
 */
#ifndef PAM_EMU_H
#define PAM_EMU_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "can_config.h"
#include "canopen401.h"
#include "emu_faults.h"
#include "pam_plant.h"
#include "rig_node.h"
#include "socketcan.h"

#define EMU_SCHEDULE_MAX 64      /* --fault entries and timed stdin lines */
#define EMU_NS_PER_S 1000000000LL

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
	struct pam_emu_fault sched[EMU_SCHEDULE_MAX];
	char sched_text[EMU_SCHEDULE_MAX][96];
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

/* CLOCK_MONOTONIC in ns: the time base of the log, the timers and the trace. */
int64_t emu_mono_ns(void);

/* One line of the event log: 'EMU <monotonic ns> t=<plant s> EVENT', flushed
 * at once so that a test reading the log sees each event as it happens. */
void emu_log(struct emu *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#endif /* PAM_EMU_H */
