/* emu_bus.h - the CAN side of the emulated node: frames out, the controller's
 * transmit error counter (TEC) with the error frames a SocketCAN controller
 * reports, and the timers of the bus (heartbeat, bus-off restart, the end of
 * error-passive, the link coming back up).
 */
#ifndef PAM_EMU_BUS_H
#define PAM_EMU_BUS_H

#include "emu.h"

/* Send one frame; a full queue or a send error is counted, not fatal. */
void emu_bus_send(struct emu *e, const struct canfd_frame *f);
/* An error frame of the given classes, ctrl in data[1], TEC in data[6]. */
void emu_bus_send_error(struct emu *e, canid_t classes, uint8_t ctrl);
/* Boot-up: the boot-up heartbeat now, the producer heartbeat from here on. */
void emu_bus_boot(struct emu *e);
/* One frame each of the kinds a master must reject (unknown id, short,
 * out of range, no NMT state, RTR). */
void emu_bus_send_garbage(struct emu *e);
/* count transmit errors: TEC += 8 each, warning / passive / bus-off on the way. */
void emu_bus_error_burst(struct emu *e, int count);
/* One successful transmission: TEC -= 1, with the state changes down. */
void emu_bus_tec_recover(struct emu *e);
/* The bus timers that are due at now (ns, monotonic). */
void emu_bus_timers(struct emu *e, int64_t now);

#endif /* PAM_EMU_BUS_H */
