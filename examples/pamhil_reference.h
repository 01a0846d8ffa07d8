/* pamhil_reference.h - the Reference samples a controller has received, and
 * which one holds for a PlantState: the newest (by seq) with seq <= the
 * state's seq, if its t_from_s <= the state's t_sim_s (after a plant reset
 * plant time restarts: a sample from before it does not hold, and none does
 * until one from after it is here). pamhild publishes the
 * Reference of a state just before the state, with the same seq and
 * t_from_s = t_sim_s (docs/topics.md). No DDS here: pamhil_client.c feeds it.
 */
#ifndef PAMHIL_REFERENCE_H
#define PAMHIL_REFERENCE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pamhil.h"

#define PAMHIL_REFERENCE_KEEP 64 /* the newest samples kept */

struct pamhil_reference_book {
	pamhil_Reference ring[PAMHIL_REFERENCE_KEEP];
	size_t next;          /* where the next one goes */
	size_t count;
	uint64_t newest_seq;  /* the highest seq received (0: none) */
};

void pamhil_reference_book_init(struct pamhil_reference_book *b);
void pamhil_reference_book_add(struct pamhil_reference_book *b, const pamhil_Reference *r);
/* The reference that holds for st, or NULL (none received that does). */
const pamhil_Reference *pamhil_reference_book_for(const struct pamhil_reference_book *b,
						  const pamhil_PlantState *st);
/* A sample with seq >= seq has been received. */
bool pamhil_reference_book_has(const struct pamhil_reference_book *b, uint64_t seq);

#endif /* PAMHIL_REFERENCE_H */
