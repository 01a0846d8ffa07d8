/* cantext.h - CAN frames as candump -L text ("185#01", "285#004B606D",
 * "205##1..." for CAN FD, "185#R" for a remote request), so that the tests
 * and docs/can.md use the same notation. Test support only.
 */
#ifndef PAM_CANTEXT_H
#define PAM_CANTEXT_H

#include <stddef.h>
#include <linux/can.h>

/* 0, or -1 if text is no frame. */
int cantext_parse(const char *text, struct canfd_frame *f);
/* "ID#DATA" (3 hex digits for a standard id, 8 for an extended one). */
void cantext_format(const struct canfd_frame *f, char *buf, size_t len);

#endif
