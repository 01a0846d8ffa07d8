/* profile.h - a reference or operator-force profile's value at a plant
 * time (docs/testing.md, "Profiles"). Pure functions. */
#ifndef PAMHIL_TEST_PROFILE_H
#define PAMHIL_TEST_PROFILE_H

#include <stdbool.h>

#include "case.h"

/* The profile's value and derivative at t_s (either pointer may be NULL).
 * false (outputs untouched) before the first segment or for an empty
 * profile (or an empty table segment). */
bool profile_eval(const struct profile *p, double t_s, double *value, double *deriv);
/* The same, but before the first segment the profile holds that segment's
 * starting value (derivative 0): a reference as pamhild replays it, from
 * t = 0. false only for an empty profile. */
bool profile_eval_held(const struct profile *p, double t_s, double *value, double *deriv);

#endif
