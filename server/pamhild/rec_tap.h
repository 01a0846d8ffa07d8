/* rec_tap.h - what the publisher thread gives the MCAP recording and the
 * black box: every period's PlantState, the valve commands the RT thread
 * applied, the OperatorInputs and Disturbances the comms thread accepted,
 * every SafetyEvent and ServerStatus, each with its log time (the server's
 * CLOCK_MONOTONIC: the end of the period, the start of the period that
 * applied a command, the arrival of an input, the event's period end, the
 * status's publication) and publish time (the sample's own time stamp: the
 * writer's source_time_ns for inputs, else the log time). Each hook costs
 * nothing while neither is on.
 */
#ifndef REC_TAP_H
#define REC_TAP_H

#include <stdint.h>

#include "pamhil.h"
#include "recorder.h"
#include "server.h"

/* Before the threads start: the recordings' metadata, the black box
 * ([log] blackbox_s > 0; one line and -1 if it cannot be made). */
int rec_tap_open(struct server *s, struct recorder *rec);
/* After the publisher's last message: the black box's pending files, then it is gone. */
void rec_tap_close(struct server *s);

void rec_tap_sample(struct server *s, struct recorder *rec, const struct hil_sample *x);
void rec_tap_valve(struct server *s, struct recorder *rec, const struct rt_msg *msg);
void rec_tap_event(struct server *s, struct recorder *rec, const pamhil_SafetyEvent *m);
void rec_tap_status(struct server *s, struct recorder *rec, const pamhil_ServerStatus *m, int64_t now_ns);
/* the comms thread's accepted inputs, from their ring */
void rec_tap_inputs(struct server *s, struct recorder *rec);
/* each publisher round: whether the other threads hand over inputs
 * (server.log_inputs), the recording's chunk time bound */
void rec_tap_tick(struct server *s, struct recorder *rec, int64_t now_ns);

#endif /* REC_TAP_H */
