/* pamhil_limits.h - the bounds of every input pamhild takes, as the wire
 * contract: the server validates against them (server/pamhild/validate.c,
 * config.c) and every client checks the same values before it sends
 * (pamctl, the examples), so that no program copies a bound by hand.
 * SI units, MPa only where a name says so.
 */
#ifndef PAMHIL_LIMITS_H
#define PAMHIL_LIMITS_H

/* identities */
#define PAMHIL_RIG_ID_MAX 65535u     /* rig_id, the @key of every sample */
#define PAMHIL_DOMAIN_MAX 232u       /* the DDS domain ids Cyclone accepts */
#define PAMHIL_RIG_ID_DEFAULT 1u

/* OperatorInput.force_N: |Q| bound by default ([server] operator_force_max_N,
 * itself at most PAMHIL_OPERATOR_FORCE_MAX_LIMIT_N): 4x the 50 N of
 * GOST EN 1005-3 */
#define PAMHIL_OPERATOR_FORCE_MAX_N 200.0
#define PAMHIL_OPERATOR_FORCE_MAX_LIMIT_N 10000.0

/* Disturbance */
#define PAMHIL_LOAD_MAX_KG 1000.0          /* FAULT_LOAD_CHANGE value */
#define PAMHIL_SENSOR_BIAS_MAX_M 1.0       /* FAULT_SENSOR_BIAS on position */
#define PAMHIL_SENSOR_BIAS_MAX_PA 1.0e6    /* ... on pressure */
#define PAMHIL_SENSOR_NOISE_MAX_M 1.0      /* FAULT_SENSOR_NOISE sigma on position */
#define PAMHIL_SENSOR_NOISE_MAX_PA 1.0e6   /* ... on pressure */
#define PAMHIL_LEAK_AREA_MAX_M2 1.0e-3     /* FAULT_LEAK: 10x the 10 mm port */
#define PAMHIL_FAULT_TIME_MAX_S 1.0e6      /* at_time_s */

/* Reference (and the reference columns of pamhild --stimulus) */
#define PAMHIL_REFERENCE_POSITION_MIN_M 0.0
#define PAMHIL_REFERENCE_POSITION_MAX_M 2.0   /* X_M set point */
#define PAMHIL_REFERENCE_VELOCITY_MAX_M_S 10.0 /* |X_M'| feed-forward */

/* StepRequest.periods */
#define PAMHIL_STEP_PERIODS_MAX 100000u

#endif /* PAMHIL_LIMITS_H */
