/* pamctl_verbs.h - the verbs of pamctl. Each parses and validates its own
 * words first (exit 2 with one line on a bad one, before touching DDS), then
 * opens a session and does its job. Each returns pamctl's exit code.
 */
#ifndef PAMCTL_VERBS_H
#define PAMCTL_VERBS_H

#include <signal.h>
#include <stdio.h>

#include "pamctl_session.h"

/* Set by SIGINT / SIGTERM: long-running verbs stop cleanly. */
extern volatile sig_atomic_t pamctl_interrupted;
void pamctl_catch_signals(void);

/* Print "pamctl: <msg>" to stderr and return PAMCTL_EXIT_USAGE. */
int pamctl_usage_error(const char *msg);

/* pamctl_verbs.c: the one-shot commands */
int pamctl_verb_valve(const struct pamctl_opts *opt, int argc, char **argv);
int pamctl_verb_operator(const struct pamctl_opts *opt, int argc, char **argv);
int pamctl_verb_safety(const struct pamctl_opts *opt, int argc, char **argv);
int pamctl_verb_record_server(const struct pamctl_opts *opt, int argc, char **argv);
int pamctl_verb_reset_plant(const struct pamctl_opts *opt, int argc, char **argv);
int pamctl_verb_step(const struct pamctl_opts *opt, int argc, char **argv);
/* pamctl_disturb.c */
int pamctl_verb_disturb(const struct pamctl_opts *opt, int argc, char **argv);
/* The disturb lines of pamctl --help, from the table the parser reads. */
void pamctl_disturb_usage(FILE *f);
/* pamctl_observe.c: the observers */
int pamctl_verb_status(const struct pamctl_opts *opt, int argc, char **argv);
int pamctl_verb_watch(const struct pamctl_opts *opt, int argc, char **argv);
int pamctl_verb_record(const struct pamctl_opts *opt, int argc, char **argv);
/* pamctl_mcap.c: record into FILE.mcap (every topic of the rig) */
int pamctl_record_mcap(const struct pamctl_opts *opt, const char *path, double for_s);
/* pamctl_scenario.c */
int pamctl_verb_scenario(const struct pamctl_opts *opt, int argc, char **argv);
/* pamctl_excite.c */
int pamctl_verb_excite(const struct pamctl_opts *opt, int argc, char **argv);

#endif /* PAMCTL_VERBS_H */
