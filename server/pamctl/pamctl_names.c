/* pamctl_names.c - names of the pamhil.idl enumerations (pamctl_names.h).
 * Trip cause and safety state names come from libpamsafety, so pamctl and
 * pamsim spell them the same way.
 */
#include <string.h>

#include "pamhil.h"
#include "pamctl_names.h"

#include "pam_safety.h"

#define COUNT_OF(a) (sizeof(a) / sizeof((a)[0]))

static const char *lookup(const char *const *table, size_t n, int32_t i)
{
	if (i < 0 || (size_t)i >= n || table[i] == NULL)
		return "unknown";
	return table[i];
}

static const char *const mode_names[] = {
	[pamhil_MODE_SIM] = "sim",
	[pamhil_MODE_LOCKSTEP] = "lockstep",
	[pamhil_MODE_RIG] = "rig",
};

static const char *const valve_names[] = {
	[pamhil_VALVE_EXHAUST] = "exhaust",
	[pamhil_VALVE_HOLD] = "hold",
	[pamhil_VALVE_FILL] = "fill",
	[pamhil_VALVE_PROPORTIONAL] = "proportional",
};


static const char *const fault_names[pamhil_FAULT_KIND_COUNT] = {
	[pamhil_FAULT_LOAD_SEPARATION] = "load_separation",
	[pamhil_FAULT_LOAD_CHANGE] = "load_change",
	[pamhil_FAULT_SENSOR_BIAS] = "sensor_bias",
	[pamhil_FAULT_SENSOR_STUCK] = "sensor_stuck",
	[pamhil_FAULT_VALVE_STUCK] = "valve_stuck",
	[pamhil_FAULT_LEAK] = "leak",
	[pamhil_FAULT_CLEAR] = "clear",
	[pamhil_FAULT_SENSOR_NOISE] = "sensor_noise",
};

static const char *const sensor_names[] = {
	[pamhil_SENSOR_PRESSURE] = "pressure",
	[pamhil_SENSOR_POSITION] = "position",
};


const char *pamctl_mode_name(int32_t mode)
{
	return lookup(mode_names, COUNT_OF(mode_names), mode);
}

const char *pamctl_valve_name(int32_t valve_mode)
{
	return lookup(valve_names, COUNT_OF(valve_names), valve_mode);
}

int32_t pamctl_valve_from_name(const char *name)
{
	if (strcmp(name, "prop") == 0)
		return pamhil_VALVE_PROPORTIONAL;
	for (size_t i = 0; i < COUNT_OF(valve_names); i++)
		if (strcmp(name, valve_names[i]) == 0)
			return (int32_t)i;
	return -1;
}


const char *pamctl_fault_name(int32_t kind)
{
	return lookup(fault_names, COUNT_OF(fault_names), kind);
}

const char *pamctl_sensor_name(int32_t channel)
{
	return lookup(sensor_names, COUNT_OF(sensor_names), channel);
}

int32_t pamctl_sensor_from_name(const char *name)
{
	for (size_t i = 0; i < COUNT_OF(sensor_names); i++)
		if (strcmp(name, sensor_names[i]) == 0)
			return (int32_t)i;
	return -1;
}

const char *pamctl_safety_state_name(int32_t state)
{
	if (state != PAM_SAFETY_NORMAL && state != PAM_SAFETY_TRIPPED)
		return "unknown";
	return pam_safety_state_name((enum pam_safety_state)state);
}

const char *pamctl_cause_name(int32_t cause)
{
	if (cause < 0 || cause >= PAM_CAUSE_COUNT)
		return "unknown";
	return pam_trip_cause_name((enum pam_trip_cause)cause);
}
