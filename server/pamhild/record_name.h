/* record_name.h - the rule for the file name a ServerCommand RECORD_START
 * names: a plain file name of the server's [log] record_dir, never a path.
 * A pure function: no file system access (the file is then created with
 * openat in that directory's descriptor, O_EXCL | O_NOFOLLOW: recorder.h).
 */
#ifndef RECORD_NAME_H
#define RECORD_NAME_H

#include <stdbool.h>
#include <stddef.h>

/* the longest name, in bytes */
#define RECORD_NAME_MAX 128
#define RECORD_NAME_MAX_S "128"

/* true if name is a recording's file name: 1..RECORD_NAME_MAX bytes of
 * ASCII letters, digits, '.', '_', '-' and '+'; not starting with '.' (so
 * neither "." nor ".." nor a hidden file), holding no "..", not starting
 * with "blackbox-" (the black box's own files); ending in ".csv" or ".mcap"
 * (any case) after at least one character. Else false and one line into msg, naming
 * ServerCommand.arg and the rule broken (the name shown with every byte
 * outside printable ASCII as '?'). */
bool record_name_check(const char *name, char *msg, size_t len);

/* name for a log line or a reason: at most cap - 1 bytes, every byte
 * outside printable ASCII as '?' */
void record_name_printable(const char *name, char *out, size_t cap);

#endif /* RECORD_NAME_H */
