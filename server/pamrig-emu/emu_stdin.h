/* emu_stdin.h - the fault commands on stdin: one per line, in the form of
 * emu_faults.h; "T:KIND" is scheduled, "KIND" applied at once, blank lines
 * and lines starting with '#' are skipped, a bad line is logged (STDIN_ERROR)
 * and the emulator goes on.
 */
#ifndef PAM_EMU_STDIN_H
#define PAM_EMU_STDIN_H

#include "emu.h"

/* Read what stdin has (it polled readable) and act on each complete line.
 * At EOF or on a read error, e->use_stdin becomes false. */
void emu_stdin_read(struct emu *e);

#endif /* PAM_EMU_STDIN_H */
