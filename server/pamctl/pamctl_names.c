/* pamctl_names.c - names of the pamhil.idl enumerations (pamctl_names.h).
 * Trip cause and safety state names come from libpamsafety when it is linked
 * (PAMCTL_HAVE_PAMSAFETY), so pamctl and pamsim spell them the same way;
 * the table below is the fallback and carries the same spellings.
 */
#include <string.h>

#include "pamhil.h"
#include "pamctl_names.h"

#ifdef PAMCTL_HAVE_PAMSAFETY
#include "pam_safety.h"
#endif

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
};

static const char *const sensor_names[] = {
	[pamhil_SENSOR_PRESSURE] = "pressure",
	[pamhil_SENSOR_POSITION] = "position",
};

#ifndef PAMCTL_HAVE_PAMSAFETY
static const char *const safety_state_names[] = {
	[pamhil_SAFETY_NORMAL] = "normal",
	[pamhil_SAFETY_TRIPPED] = "tripped",
};

static const char *const cause_names[pamhil_CAUSE_COUNT] = {
	[pamhil_CAUSE_NONE] = "none",
	[pamhil_CAUSE_OVERSPEED] = "overspeed",
	[pamhil_CAUSE_LOAD_SEPARATION] = "load_separation",
	[pamhil_CAUSE_WATCHDOG] = "watchdog",
	[pamhil_CAUSE_PRESSURE_LIMIT] = "pressure_limit",
	[pamhil_CAUSE_STROKE_LIMIT] = "stroke_limit",
	[pamhil_CAUSE_POSITION_LIMIT] = "position_limit",
	[pamhil_CAUSE_CAN_HEARTBEAT] = "can_heartbeat",
	[pamhil_CAUSE_CAN_BUS_OFF] = "can_bus_off",
	[pamhil_CAUSE_CAN_ERROR_PASSIVE] = "can_error_passive",
	[pamhil_CAUSE_CAN_STALE_PDO] = "can_stale_pdo",
	[pamhil_CAUSE_RESIDUAL] = "residual",
};
#endif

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

#ifdef PAMCTL_HAVE_PAMSAFETY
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
#else
const char *pamctl_safety_state_name(int32_t state)
{
	return lookup(safety_state_names, COUNT_OF(safety_state_names), state);
}

const char *pamctl_cause_name(int32_t cause)
{
	return lookup(cause_names, COUNT_OF(cause_names), cause);
}
#endif
