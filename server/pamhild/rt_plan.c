/* RT-SAFE */
/* rt_plan.c - the RT loop's arithmetic (see rt_plan.h). */
#include "rt_plan.h"

int64_t rt_plan_stall_ns(int64_t wake_ns, int64_t planned_ns, int64_t period_ns)
{
	int64_t late = wake_ns - planned_ns;
	return late > period_ns ? late - period_ns : 0;
}

struct rt_plan_next rt_plan_after_period(int64_t planned_ns, int64_t end_ns, int64_t period_ns,
					 bool skip)
{
	struct rt_plan_next n = {.next_ns = planned_ns + period_ns, .overrun = false, .missed = 0};
	if (end_ns > n.next_ns) {
		int64_t missed = (end_ns - n.next_ns) / period_ns + 1;
		n.overrun = true;
		if (skip) {
			n.next_ns += missed * period_ns;
			n.missed = (uint64_t)missed;
		}
	}
	return n;
}

uint64_t rt_plan_periods(double duration_s, double rate_hz)
{
	return duration_s > 0 ? (uint64_t)(duration_s * rate_hz + 0.5) : UINT64_MAX;
}
