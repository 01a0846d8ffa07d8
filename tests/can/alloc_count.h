/* alloc_count.h - counts malloc/calloc/realloc/aligned allocations of the
 * whole process (the definitions in alloc_count.c interpose glibc's), so a
 * test can prove an RT path allocates nothing. Test support only.
 */
#ifndef PAM_ALLOC_COUNT_H
#define PAM_ALLOC_COUNT_H

unsigned long alloc_count(void);
/* -1 if interposition does not work in this binary (then counts mean nothing). */
int alloc_count_selftest(void);

#endif
