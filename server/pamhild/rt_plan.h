/* RT-SAFE */
/* rt_plan.h - the RT loop's arithmetic, as pure functions (unit-tested on
 * their own, as libuv keeps uv__next_timeout): how long the server itself
 * stalled, when the next period starts after an overrun, which commands a
 * lockstep step releases, how many periods a --duration is. */
#ifndef RT_PLAN_H
#define RT_PLAN_H

#include <stdbool.h>
#include <stdint.h>

/* How late a wake was beyond one whole period: time in which the server
 * itself did not run (the watchdog does not count it against the
 * controller). 0 for a wake less than a period late. */
int64_t rt_plan_stall_ns(int64_t wake_ns, int64_t planned_ns, int64_t period_ns);

struct rt_plan_next {
	int64_t next_ns;     /* the next period's planned start */
	bool overrun;        /* the period ended after the next one should have started */
	uint64_t missed;     /* periods skipped (skip policy), else 0 */
};

/* After a period planned at planned_ns that ended at end_ns: the next
 * start is one period on; after an overrun the skip policy moves it past
 * every start already missed (so the loop never runs periods back to back),
 * catch-up keeps it (they run late, back to back). */
struct rt_plan_next rt_plan_after_period(int64_t planned_ns, int64_t end_ns, int64_t period_ns,
					 bool skip);

/* Lockstep: a command numbered seq is taken by a step that releases up to
 * limit (0: no limit); a newer one waits in its ring for a later step, so a
 * run does not depend on when the controller's next command arrives. */
static inline bool rt_plan_releases(uint64_t seq, uint64_t limit)
{
	return limit == 0 || seq <= limit;
}

/* The periods of a run of duration_s at rate_hz (0: until stopped). */
uint64_t rt_plan_periods(double duration_s, double rate_hz);

#endif /* RT_PLAN_H */
