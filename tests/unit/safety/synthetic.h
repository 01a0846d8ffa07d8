/* synthetic.h - hand-made trajectories for the safety unit tests: a
 * lift-lower cycle shaped like the paper's (Table 5, fill at 0 s, exhaust
 * at 4 s) and the first 50 ms after a load separation, both consistent
 * with the force balance of eq. (5) so the monitors see what a plant would
 * show them. Not a plant: x(t) is prescribed and the muscle force is the
 * one that motion needs.
 */
#ifndef SAFETY_SYNTHETIC_H
#define SAFETY_SYNTHETIC_H

#include "pam_safety.h"

/* Lift-off at 0.2 s, 1.0 s up to x = 0.24 m (X_M 1.2 m), rest, down from
 * 4.1 s, landing on the lower stop at 5.0 s with x' = -0.53 m/s (a plastic
 * impact: x' jumps to 0), rest. Load m_kg on the Table 5 manipulator. */
void synthetic_lift_lower(const struct pam_safety_model *m, double load_kg, double t_s,
			  struct pam_safety_inputs *in);

/* At rest at x0 holding load_kg until t0_s; the load is lost at t0_s and
 * the arm accelerates under the (held) muscle force, h x' braking it. */
void synthetic_separation(const struct pam_safety_model *m, double load_kg, double x0_m,
			  double t0_s, double t_s, struct pam_safety_inputs *in);

/* Fill the non-motion fields with a healthy server: fresh command, CAN ok. */
void synthetic_healthy(struct pam_safety_inputs *in);

#endif
