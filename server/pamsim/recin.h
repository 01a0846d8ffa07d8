/* recin.h - a pamhild recording read for replay with idl/'s one reader
 * (pamhil_recording.h): the applied inputs of every period and the measured
 * x and p. The header names the columns (any order, extra columns ignored);
 * every cell the replay needs must be a finite number in its bound, the
 * time strictly increasing with steps the plant can take. Errors name the
 * file, the line and the column. */
#ifndef PAMSIM_RECIN_H
#define PAMSIM_RECIN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

struct recin {
	size_t n;
	double *t_s;
	double *x_m;                /* measured contraction */
	double *p_gauge_Pa;         /* measured p - p_A */
	double *v_m_s;              /* x' as recorded (0 if the column is absent) */
	double *load_kg;
	double *operator_force_N;
	int *valve_mode;            /* enum pam_valve_mode */
	double *valve_u;
	bool *damper;
	uint32_t *faults;           /* 0 if the column is absent */
	size_t rows_with_damper;
	size_t rows_with_proportional;
	size_t rows_measured;       /* rig: x and p from the sensors (column measured) */
};

/* 0, or -1 with one line in msg ("FILE line L, column C (NAME): ..."). */
int recin_read(const char *path, struct recin *out, char *msg, size_t len);
void recin_free(struct recin *r);

#endif /* PAMSIM_RECIN_H */
