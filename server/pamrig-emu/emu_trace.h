/* emu_trace.h - the --trace CSV: one row per SYNC with the outputs the node
 * applied and the plant's state after the step,
 *   t_s,mono_ns,valve,u,damper,x_m,v_m_s,p_Pa,arm_m
 * (valve: enum pam_co_valve; u: the proportional set point, -1..1; damper 0/1).
 */
#ifndef PAM_EMU_TRACE_H
#define PAM_EMU_TRACE_H

#include "emu.h"

/* Open path for writing and write the header into e->trace. 0, or -1 with
 * the error on stderr. */
int emu_trace_open(struct emu *e, const char *path);
/* One row, if a trace is open: now is the SYNC's arrival (monotonic ns). */
void emu_trace_row(struct emu *e, int64_t now, const struct pam_co_outputs *out);
void emu_trace_close(struct emu *e);

#endif /* PAM_EMU_TRACE_H */
