/* report_file.h - see report_file.c. */
#ifndef PAMHIL_TEST_REPORT_FILE_H
#define PAMHIL_TEST_REPORT_FILE_H

#include <stdbool.h>
#include <stddef.h>

/* write_failed: writing tmp went wrong (errno says why). Renames tmp to
 * path, or removes it; 0, or -1 with one line in err. */
int report_file_commit(const char *tmp, const char *path, bool write_failed, char *err, size_t errlen);

#endif
