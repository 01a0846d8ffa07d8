/* alloc_count.c - interposes malloc and friends to count allocations (see
 * alloc_count.h); forwards to glibc's __libc_* implementations. */
#include "alloc_count.h"

#include <stddef.h>
#include <stdlib.h>

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);

static volatile unsigned long allocations;

void *malloc(size_t n)
{
	allocations++;
	return __libc_malloc(n);
}

void *calloc(size_t a, size_t b)
{
	allocations++;
	return __libc_calloc(a, b);
}

void *realloc(void *p, size_t n)
{
	allocations++;
	return __libc_realloc(p, n);
}

void *memalign(size_t al, size_t n)
{
	allocations++;
	return __libc_memalign(al, n);
}

int posix_memalign(void **out, size_t al, size_t n)
{
	allocations++;
	void *p = __libc_memalign(al, n);
	if (!p)
		return 12; /* ENOMEM */
	*out = p;
	return 0;
}

void *aligned_alloc(size_t al, size_t n)
{
	allocations++;
	return __libc_memalign(al, n);
}

unsigned long alloc_count(void)
{
	return allocations;
}

int alloc_count_selftest(void)
{
	unsigned long before = allocations;
	char *volatile p = malloc(16);
	free(p);
	return allocations == before + 1 ? 0 : -1;
}
