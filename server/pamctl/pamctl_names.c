/* pamctl_names.c - command-line names of the IDL enumerations
 * (pamctl_names.h), looked up in idl/'s one table of them. */
#include <string.h>

#include "pamctl_names.h"
#include "pamhil_types.h"

static int32_t wire_value(const struct pamhil_enum *e, const char *name)
{
	int32_t v;
	return pamhil_enum_value(e, name, &v) == 0 ? v : -1;
}

int32_t pamctl_valve_from_name(const char *name)
{
	if (strcmp(name, "prop") == 0)
		return pamhil_VALVE_PROPORTIONAL;
	return wire_value(&pamhil_enum_VALVE, name);
}

int32_t pamctl_sensor_from_name(const char *name)
{
	return wire_value(&pamhil_enum_SENSOR, name);
}
