/* emu_sync.h - the frames the node receives, and its period: each SYNC (CiA
 * 301 synchronous PDOs) applies the RPDOs received before it, steps the plant
 * by one period and answers with TPDO1 + TPDO2 (with --sample at-sync the
 * TPDOs carry the state before the step, as a real node samples).
 */
#ifndef PAM_EMU_SYNC_H
#define PAM_EMU_SYNC_H

#include "emu.h"

/* Receive and handle what the socket holds (NMT, SYNC, RPDOs), in batches,
 * until it is empty. */
void emu_sync_handle_frames(struct emu *e);

#endif /* PAM_EMU_SYNC_H */
