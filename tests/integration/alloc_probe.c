/* alloc_probe.c - LD_PRELOAD library for the RT allocation test: counts
 * every malloc/calloc/realloc/free/memalign made by a thread after that
 * thread called pamhil_alloc_probe_rt_steady() (pamhild's RT thread does so
 * once its warm-up periods are done; pamhild finds the function with dlsym
 * only when this library is preloaded), or between
 * pamhil_alloc_probe_section(1) and (0) (the periods of a lockstep step
 * that runs on the DDS thread which received it). At exit the counts go to the file
 * named by PAMHIL_ALLOC_PROBE_OUT ("allocations N frees N armed 0|1").
 */
#include <malloc.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void __libc_free(void *);
extern void *__libc_memalign(size_t, size_t);

static _Thread_local int armed __attribute__((tls_model("initial-exec")));
static atomic_ulong allocations, frees;
static atomic_int ever_armed;

void pamhil_alloc_probe_rt_steady(void);
void pamhil_alloc_probe_rt_steady(void)
{
	armed = 1;
	atomic_store(&ever_armed, 1);
}

/* The calling thread counts while on: a lockstep step's periods on a DDS
 * thread, whose DDS calls around them allocate by design. */
void pamhil_alloc_probe_section(int on);
void pamhil_alloc_probe_section(int on)
{
	armed = on;
	if (on)
		atomic_store(&ever_armed, 1);
}

void *malloc(size_t n)
{
	if (armed)
		atomic_fetch_add(&allocations, 1);
	return __libc_malloc(n);
}

void *calloc(size_t a, size_t b)
{
	if (armed)
		atomic_fetch_add(&allocations, 1);
	return __libc_calloc(a, b);
}

void *realloc(void *p, size_t n)
{
	if (armed)
		atomic_fetch_add(&allocations, 1);
	return __libc_realloc(p, n);
}

void free(void *p)
{
	if (armed && p != NULL)
		atomic_fetch_add(&frees, 1);
	__libc_free(p);
}

void *memalign(size_t align, size_t n)
{
	if (armed)
		atomic_fetch_add(&allocations, 1);
	return __libc_memalign(align, n);
}

void *aligned_alloc(size_t align, size_t n)
{
	return memalign(align, n);
}

int posix_memalign(void **out, size_t align, size_t n)
{
	void *p = memalign(align, n);
	if (p == NULL)
		return 12; /* ENOMEM */
	*out = p;
	return 0;
}

__attribute__((destructor)) static void report(void)
{
	const char *path = getenv("PAMHIL_ALLOC_PROBE_OUT");
	if (path == NULL)
		return;
	FILE *f = fopen(path, "w");
	if (f == NULL)
		return;
	fprintf(f, "allocations %lu frees %lu armed %d\n", atomic_load(&allocations),
		atomic_load(&frees), atomic_load(&ever_armed));
	fclose(f);
}
