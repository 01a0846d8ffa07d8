/* emu_stdin.c - the fault commands on stdin (emu_stdin.h). A line longer
 * than the buffer is cut into pieces, each handled as a line of its own.
 */
#include <errno.h>
#include <unistd.h>

#include "emu_inject.h"
#include "emu_stdin.h"

static void handle_line(struct emu *e, const char *line)
{
	struct pam_emu_fault f;
	char msg[200];
	const char *p = line;
	while (*p == ' ' || *p == '\t')
		p++;
	if (*p == '\0' || *p == '#')
		return;
	if (pam_emu_fault_parse(p, &f, msg, sizeof msg)) {
		emu_log(e, "STDIN_ERROR %s", msg);
		return;
	}
	if (f.timed && emu_inject_schedule_add(e, &f, p))
		emu_log(e, "STDIN_ERROR schedule full (%d faults)", EMU_SCHEDULE_MAX);
	else if (!f.timed)
		emu_inject_apply(e, &f, p);
}

void emu_stdin_read(struct emu *e)
{
	char buf[256];
	ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
	if (n <= 0) {
		if (n == 0 || (errno != EINTR && errno != EAGAIN))
			e->use_stdin = false; /* EOF: faults from the schedule only */
		return;
	}
	for (ssize_t i = 0; i < n; i++) {
		if (buf[i] == '\n' || e->line_len == sizeof e->line - 1) {
			e->line[e->line_len] = '\0';
			handle_line(e, e->line);
			e->line_len = 0;
		} else {
			e->line[e->line_len++] = buf[i];
		}
	}
}
