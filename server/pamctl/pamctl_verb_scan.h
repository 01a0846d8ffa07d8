/* pamctl_verb_scan.h - what the verbs' files share to read their words: the
 * scan of flags and positional words, ending the verb with exit 2 and one
 * line on a bad word, and the longest duration a verb runs for.
 */
#ifndef PAMCTL_VERB_SCAN_H
#define PAMCTL_VERB_SCAN_H

#include "pamctl_args.h"
#include "pamctl_verbs.h"

#define FOR_MAX_S 86400.0 /* --for: at most a day */

#define N_OF(a) (sizeof(a) / sizeof((a)[0]))

/* Scan the verb's words; on a bad one print it and return the usage code. */
#define SCAN_OR_USAGE(verb, flags, pos, npos)                                                    \
	do {                                                                                     \
		struct pamctl_err e_;                                                            \
		if (pamctl_scan_args((verb), argc, argv, (flags), N_OF(flags), (pos), N_OF(pos), \
				     &(npos), &e_) < 0)                                          \
			return pamctl_usage_error(e_.msg);                                       \
	} while (0)

/* The same for a verb without flags. */
#define SCAN_POS_OR_USAGE(verb, pos, npos)                                                       \
	do {                                                                                     \
		struct pamctl_err e_;                                                            \
		if (pamctl_scan_args((verb), argc, argv, NULL, 0, (pos), N_OF(pos), &(npos),     \
				     &e_) < 0)                                                   \
			return pamctl_usage_error(e_.msg);                                       \
	} while (0)

#endif /* PAMCTL_VERB_SCAN_H */
