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

#endif
