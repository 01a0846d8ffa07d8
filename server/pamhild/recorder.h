/* recorder.h - the CSV recording of every period's state (pamhild --record,
 * ServerCommand RECORD_START), in the columns of idl/pamhil_recording.h.
 * Written by the publisher thread, never by the RT thread; buffered, flushed
 * on stop and on exit.
 */
#ifndef RECORDER_H
#define RECORDER_H

#include <stdbool.h>
#include <stdio.h>

#include "hil_core.h"

struct recorder {
	FILE *f;
	char path[4096];
	unsigned long long rows;
	char *buf;
};

int recorder_open(struct recorder *r, const char *path, char *msg, size_t len);
void recorder_write(struct recorder *r, const struct hil_sample *s, double p_atm_Pa);
void recorder_close(struct recorder *r);
bool recorder_active(const struct recorder *r);

#endif /* RECORDER_H */
