/* pamhil_reference.c - which received Reference holds (pamhil_reference.h). */
#include <string.h>

#include "pamhil_reference.h"

void pamhil_reference_book_init(struct pamhil_reference_book *b)
{
	memset(b, 0, sizeof *b);
}

void pamhil_reference_book_add(struct pamhil_reference_book *b, const pamhil_Reference *r)
{
	b->ring[b->next] = *r;
	b->next = (b->next + 1) % PAMHIL_REFERENCE_KEEP;
	if (b->count < PAMHIL_REFERENCE_KEEP)
		b->count++;
	if (r->seq > b->newest_seq)
		b->newest_seq = r->seq;
}

const pamhil_Reference *pamhil_reference_book_for(const struct pamhil_reference_book *b,
						  const pamhil_PlantState *st)
{
	const pamhil_Reference *best = NULL;
	for (size_t k = 0; k < b->count; k++) {
		const pamhil_Reference *r = &b->ring[k];
		if (r->seq <= st->seq && (best == NULL || r->seq > best->seq))
			best = r;
	}
	return best != NULL && best->t_from_s <= st->t_sim_s ? best : NULL;
}

bool pamhil_reference_book_has(const struct pamhil_reference_book *b, uint64_t seq)
{
	return b->newest_seq != 0 && b->newest_seq >= seq;
}
