/* report_file.c - a report written whole or not at all: into a temporary
 * file beside it, then renamed over it (a reader never sees half a report). */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "report_file.h"

int report_file_commit(const char *tmp, const char *path, bool write_failed, char *err, size_t errlen)
{
	if (write_failed) {
		snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
		remove(tmp);
		return -1;
	}
	if (rename(tmp, path) != 0) {
		snprintf(err, errlen, "%s: cannot rename into place: %s", path, strerror(errno));
		remove(tmp);
		return -1;
	}
	return 0;
}
