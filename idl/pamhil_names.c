/* RT-SAFE */
/* pamhil_names.c - lookups in the generated type and enum tables
 * (pamhil_types.h): no allocation, no I/O. */
#include <string.h>

#include "pamhil_types.h"

const struct pamhil_type *pamhil_type_by_name(const char *name)
{
	if (name == NULL)
		return NULL;
	if (strncmp(name, "pamhil::", 8) == 0)
		name += 8;
	else if (strncmp(name, "pamhil_", 7) == 0)
		name += 7;
	for (unsigned i = 0; i < pamhil_type_count; i++)
		if (strcmp(pamhil_types[i]->name, name) == 0)
			return pamhil_types[i];
	return NULL;
}

const struct pamhil_field *pamhil_type_field(const struct pamhil_type *t, const char *name)
{
	for (unsigned i = 0; t != NULL && name != NULL && i < t->n_fields; i++)
		if (strcmp(t->fields[i].name, name) == 0)
			return &t->fields[i];
	return NULL;
}

const struct pamhil_enum *pamhil_enum_by_prefix(const char *prefix)
{
	for (unsigned i = 0; prefix != NULL && i < pamhil_enum_count; i++)
		if (strcmp(pamhil_enums[i]->prefix, prefix) == 0)
			return pamhil_enums[i];
	return NULL;
}

const char *pamhil_enum_name(const struct pamhil_enum *e, int32_t v)
{
	for (unsigned i = 0; e != NULL && i < e->n_values; i++)
		if (e->values[i].value == v)
			return e->values[i].name;
	return "unknown";
}

int pamhil_enum_value(const struct pamhil_enum *e, const char *name, int32_t *v)
{
	for (unsigned i = 0; e != NULL && name != NULL && i < e->n_values; i++)
		if (strcmp(e->values[i].name, name) == 0) {
			*v = e->values[i].value;
			return 0;
		}
	return -1;
}

const char *pamhil_cause_name(int32_t cause)
{
	return pamhil_enum_name(&pamhil_enum_CAUSE, cause);
}

const char *pamhil_safety_state_name(int32_t state)
{
	return pamhil_enum_name(&pamhil_enum_SAFETY, state);
}

const char *pamhil_mode_name(int32_t mode)
{
	return pamhil_enum_name(&pamhil_enum_MODE, mode);
}

const char *pamhil_valve_name(int32_t mode)
{
	return pamhil_enum_name(&pamhil_enum_VALVE, mode);
}

const char *pamhil_fault_name(int32_t kind)
{
	return pamhil_enum_name(&pamhil_enum_FAULT, kind);
}

const char *pamhil_sensor_name(int32_t channel)
{
	return pamhil_enum_name(&pamhil_enum_SENSOR, channel);
}

const char *pamhil_reject_name(int cause)
{
	return pamhil_enum_name(&pamhil_enum_REJECT, cause);
}
