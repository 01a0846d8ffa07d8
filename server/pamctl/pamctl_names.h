/* pamctl_names.h - the names pamctl prints and parses for the enumerations
 * of idl/pamhil.idl (server modes, valve modes, reject causes, fault kinds,
 * safety states and trip causes). Scripts rely on these spellings: they are
 * documented in docs/topics.md and must not change.
 */
#ifndef PAMCTL_NAMES_H
#define PAMCTL_NAMES_H

#include <stdint.h>

/* "sim", "lockstep", "rig"; "unknown" out of range. */
const char *pamctl_mode_name(int32_t mode);
/* "exhaust", "hold", "fill", "proportional"; "unknown" out of range. */
const char *pamctl_valve_name(int32_t valve_mode);
/* Parse "fill", "hold", "exhaust", "prop"/"proportional"; -1 if unknown. */
int32_t pamctl_valve_from_name(const char *name);
/* FAULT_* as "load_separation", "load_change", ...; "unknown" out of range. */
const char *pamctl_fault_name(int32_t kind);
/* SENSOR_*: "pressure", "position"; parse: -1 if unknown. */
const char *pamctl_sensor_name(int32_t channel);
int32_t pamctl_sensor_from_name(const char *name);
/* SAFETY_*: "normal", "tripped"; CAUSE_*: "none", "overspeed",
 * "load_separation", "watchdog", ... (the names of pam_trip_cause_name()). */
const char *pamctl_safety_state_name(int32_t state);
const char *pamctl_cause_name(int32_t cause);

#endif /* PAMCTL_NAMES_H */
