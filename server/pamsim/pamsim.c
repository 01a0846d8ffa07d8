/* pamsim - offline runs of the PAM manipulator plant: the paper's scenarios
 * with their headline figures, CSV traces and gnuplot PNGs, the static force
 * and equilibrium tables, a least-squares fit of eq. (1) to a measured force
 * map, and `pamsim paper`, which reproduces every figure at once. One file a
 * command (cmd_*.c); bad input exits 2 with one line naming what is wrong. */
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "commands.h"

int main(int argc, char **argv)
{
	gsl_set_error_handler_off(); /* every GSL status is checked */
	if (argc < 2)
		die("a command is missing (scenario, force, equilibrium, fit, identify, params, paper; "
		    "--help)");
	const char *cmd = argv[1];
	if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
		fputs(pamsim_usage_text, stdout);
		return 0;
	}
	if (strcmp(cmd, "scenario") == 0)
		return cmd_scenario(argc - 1, argv + 1);
	if (strcmp(cmd, "force") == 0)
		return cmd_force(argc - 1, argv + 1);
	if (strcmp(cmd, "equilibrium") == 0)
		return cmd_equilibrium(argc - 1, argv + 1);
	if (strcmp(cmd, "fit") == 0)
		return cmd_fit(argc - 1, argv + 1);
	if (strcmp(cmd, "params") == 0) {
		if (argc > 2)
			die("params: unexpected argument '%s'", argv[2]);
		pam_params_describe(stdout);
		return 0;
	}
	if (strcmp(cmd, "identify") == 0)
		return cmd_identify(argc - 1, argv + 1);
	if (strcmp(cmd, "paper") == 0)
		return cmd_paper(argc - 1, argv + 1);
	die("unknown command '%s' (scenario, force, equilibrium, fit, identify, params, paper)", cmd);
}
