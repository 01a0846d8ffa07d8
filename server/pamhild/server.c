/* server.c - the channels between pamhild's threads and the count of refused inputs (see server.h). */
#include "pamhil_topics.h"
#include "runtime.h"
#include "server.h"

int server_rings_init(struct server *s)
{
	if (spsc_ring_init(&s->valve_ring, sizeof(struct hil_valve_cmd), 256) ||
	    spsc_ring_init(&s->op_ring, sizeof(struct hil_operator_cmd), 256) ||
	    spsc_ring_init(&s->fault_ring, sizeof(struct hil_fault), 64) ||
	    spsc_ring_init(&s->ctrl_ring, sizeof(int), 64) ||
	    spsc_ring_init(&s->step_ring, sizeof(struct rt_step_request), 256) ||
	    spsc_ring_init(&s->out_ring, sizeof(struct rt_msg), 1 << 15) ||
	    spsc_ring_init(&s->rec_ring, sizeof(struct rec_request), 64) ||
	    spsc_ring_init(&s->input_log_ring, sizeof(struct input_log_msg), 4096))
		return -1;
	if (sem_init(&s->step_sem, 0, 0) || sem_init(&s->out_sem, 0, 0))
		return -1;
	return 0;
}

void server_rings_fini(struct server *s)
{
	spsc_ring_fini(&s->input_log_ring);
	spsc_ring_fini(&s->rec_ring);
	spsc_ring_fini(&s->out_ring);
	spsc_ring_fini(&s->step_ring);
	spsc_ring_fini(&s->ctrl_ring);
	spsc_ring_fini(&s->fault_ring);
	spsc_ring_fini(&s->op_ring);
	spsc_ring_fini(&s->valve_ring);
	sem_destroy(&s->out_sem);
	sem_destroy(&s->step_sem);
}

bool server_log_reject(uint64_t n)
{
	return n <= 10 || n % 1000 == 0;
}

void server_count_reject(struct server *s, int cause, const char *msg)
{
	if (cause < 0 || cause >= pamhil_REJECT_COUNT)
		return;
	uint64_t n = atomic_fetch_add(&s->rejected[cause], 1) + 1;
	if (server_log_reject(n))
		server_log(1, "rejected (%s, %llu so far): %s", pamhil_reject_name(cause),
			   (unsigned long long)n, msg);
}
