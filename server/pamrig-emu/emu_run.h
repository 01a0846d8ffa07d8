/* emu_run.h - the emulator's loop: boot the node, then ppoll() the socket and
 * stdin until the next timer, handle what came, run the fault schedule and
 * the bus timers; until a quit fault, --duration, SIGINT or SIGTERM.
 */
#ifndef PAM_EMU_RUN_H
#define PAM_EMU_RUN_H

#include "emu.h"

/* SIGINT and SIGTERM end the loop; SIGPIPE is ignored (a closed log pipe). */
void emu_run_signals_install(void);
/* The loop, from START to the EXIT line of counters. 0, or 1 when ppoll fails. */
int emu_run(struct emu *e);

#endif /* PAM_EMU_RUN_H */
