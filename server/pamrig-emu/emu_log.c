/* emu_log.c - pamrig-emu's clock and event log (emu.h). */
#include <stdarg.h>
#include <time.h>

#include "emu.h"

int64_t emu_mono_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * EMU_NS_PER_S + ts.tv_nsec;
}

void emu_log(struct emu *e, const char *fmt, ...)
{
	va_list ap;
	fprintf(e->log, "EMU %lld t=%.4f ", (long long)emu_mono_ns(), e->t_plant);
	va_start(ap, fmt);
	vfprintf(e->log, fmt, ap);
	va_end(ap);
	fputc('\n', e->log);
	fflush(e->log);
}
