/* ident_stats.h - the statistics of a replay against its recording (pamsim
 * identify): the channels' noise and the residuals (ident_noise_sigma and
 * ident_residuals are ident.h's API). */
#ifndef PAMSIM_IDENT_STATS_H
#define PAMSIM_IDENT_STATS_H

#include "recin.h"

/* the channels' noise as the fit weighs it: ident_noise_sigma of the
 * recording, held above a floor (a noise-free recording) */
double ident_sigma_x_m(const struct recin *r);
double ident_sigma_p_Pa(const struct recin *r);

#endif /* PAMSIM_IDENT_STATS_H */
