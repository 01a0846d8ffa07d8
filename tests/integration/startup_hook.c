/* startup_hook.c - LD_PRELOAD library for the start-up test: pamhild calls
 * pamhil_startup_phase_hook(phase) as each start-up phase begins (it finds
 * the function with dlsym only when this library is preloaded). The phase
 * named by PAMHIL_TEST_HOLD_PHASE is held for PAMHIL_TEST_HOLD_S seconds
 * (default 1), with one line on stderr when the hold begins, so that a test
 * can send a signal in exactly that phase, or see a phase that never ends.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void pamhil_startup_phase_hook(const char *phase);
void pamhil_startup_phase_hook(const char *phase)
{
	const char *hold = getenv("PAMHIL_TEST_HOLD_PHASE");
	if (hold == NULL || strcmp(hold, phase) != 0)
		return;
	const char *v = getenv("PAMHIL_TEST_HOLD_S");
	double s = v != NULL ? atof(v) : 1.0;
	fprintf(stderr, "startup_hook: holding phase '%s' for %g s\n", phase, s);
	struct timespec t = {.tv_sec = (time_t)s, .tv_nsec = (long)((s - (double)(time_t)s) * 1e9)};
	while (nanosleep(&t, &t) != 0)
		;
}
