/* emu_inject.h - fault injection: what each fault of emu_faults.h does to the
 * emulated node and plant, the schedule of timed faults, and the sensor
 * readings as the faults distort them.
 */
#ifndef PAM_EMU_INJECT_H
#define PAM_EMU_INJECT_H

#include "emu.h"

/* Apply f now; text is the fault as given, for the log. */
void emu_inject_apply(struct emu *e, const struct pam_emu_fault *f, const char *text);
/* Add a timed fault to the schedule (kept in order of time; equal times in
 * the given order). 0, or -1 when it holds EMU_SCHEDULE_MAX already. */
int emu_inject_schedule_add(struct emu *e, const struct pam_emu_fault *f, const char *text);
/* Apply every scheduled fault whose time has come on the fault clock. */
void emu_inject_schedule_run(struct emu *e);
/* The pressure [Pa, as the sensor reads] and position [m, as the sensor
 * reads] the node reports now: the plant's state with bias and stuck faults. */
void emu_inject_readings(struct emu *e, double *p_sensor, double *x_sensor);

#endif /* PAM_EMU_INJECT_H */
