/* commands.h - pamsim's commands, each main-like (argv[0] is the command's
 * name): exit status 0, 1 on a failure, 2 (die) on bad input. */
#ifndef PAMSIM_COMMANDS_H
#define PAMSIM_COMMANDS_H

#include "cli.h"

int cmd_scenario(int argc, char **argv);
int cmd_force(int argc, char **argv);
int cmd_equilibrium(int argc, char **argv);
int cmd_fit(int argc, char **argv);
int cmd_paper(int argc, char **argv);
int cmd_identify(int argc, char **argv);

#endif /* PAMSIM_COMMANDS_H */
