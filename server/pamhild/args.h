/* args.h - pamhild's command line: flags over the config file over the
 * defaults (docs/server.md). */
#ifndef PAMHILD_ARGS_H
#define PAMHILD_ARGS_H

#include <stdbool.h>

#include "config.h"

/* 0 with *cfg built, or -1 after one line on stderr naming the flag, key
 * or file and its bound. --help and --describe-config print and exit 0. */
int pamhild_parse_args(int argc, char **argv, struct server_config *cfg, bool *print_config);

#endif /* PAMHILD_ARGS_H */
