/* pamctl_names.h - the names pamctl parses on its command line for the
 * enumerations of idl/pamhil.idl. The names it prints are idl/'s
 * (pamhil_types.h: pamhil_mode_name(), pamhil_cause_name(), ...), the
 * spellings docs/topics.md lists. */
#ifndef PAMCTL_NAMES_H
#define PAMCTL_NAMES_H

#include <stdint.h>

/* "fill", "hold", "exhaust", "prop" / "proportional"; -1 if none. */
int32_t pamctl_valve_from_name(const char *name);
/* "pressure", "position"; -1 if none. */
int32_t pamctl_sensor_from_name(const char *name);

#endif /* PAMCTL_NAMES_H */
