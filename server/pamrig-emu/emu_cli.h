/* emu_cli.h - pamrig-emu's command line and its INI file ([can] keys as for
 * pamhild, [plant] parameters as for pamsim): every option checked against
 * its bound, with one line naming the option on stderr when it is not.
 */
#ifndef PAM_EMU_CLI_H
#define PAM_EMU_CLI_H

#include "emu.h"

/* What the command line names that main opens. */
struct emu_cli {
	const char *iface;       /* --iface, applied after the [can] keys */
	const char *log_path;    /* --log, NULL: stderr */
	const char *trace_path;  /* --trace, NULL: none */
	int hb_ms;               /* --heartbeat-ms, -1: [can] heartbeat_period_ms */
};

/* Fill e with the defaults, then the options of argv over them, then check
 * the whole. -1: run the emulator; otherwise the exit code (0 after --help or
 * --describe-can, 2 for a bad option). */
int emu_cli_parse(struct emu *e, struct emu_cli *cli, int argc, char **argv);

#endif /* PAM_EMU_CLI_H */
