/* safety_names.c - the names of causes, states and actions as they appear
 * in config keys, JSON (`pamctl safety status --json`) and logs, and the
 * text form of an action set ("damper,hold").
 * RT-SAFE: no allocation, no I/O, no locks (static tables, snprintf).
 */
#include <stdio.h>
#include <string.h>

#include "safety_internal.h"

static const char *const cause_names[PAM_CAUSE_COUNT] = {
	[PAM_CAUSE_NONE] = "none",
	[PAM_CAUSE_OVERSPEED] = "overspeed",
	[PAM_CAUSE_LOAD_SEPARATION] = "load_separation",
	[PAM_CAUSE_WATCHDOG] = "watchdog",
	[PAM_CAUSE_PRESSURE_LIMIT] = "pressure_limit",
	[PAM_CAUSE_STROKE_LIMIT] = "stroke_limit",
	[PAM_CAUSE_POSITION_LIMIT] = "position_limit",
	[PAM_CAUSE_CAN_HEARTBEAT] = "can_heartbeat",
	[PAM_CAUSE_CAN_BUS_OFF] = "can_bus_off",
	[PAM_CAUSE_CAN_ERROR_PASSIVE] = "can_error_passive",
	[PAM_CAUSE_CAN_STALE_PDO] = "can_stale_pdo",
	[PAM_CAUSE_RESIDUAL] = "residual",
};

static const struct {
	uint32_t bit;
	const char *name;
} action_names[] = {
	{PAM_ACTION_DAMPER, "damper"},
	{PAM_ACTION_VALVE_HOLD, "hold"},
	{PAM_ACTION_VALVE_SAFE, "safe"},
	{PAM_ACTION_BLOCK_COMMANDS, "block"},
};
#define ACTION_NAME_COUNT (sizeof action_names / sizeof action_names[0])

const char *pam_trip_cause_name(enum pam_trip_cause c)
{
	return (unsigned)c < PAM_CAUSE_COUNT ? cause_names[c] : "unknown";
}

enum pam_trip_cause pam_trip_cause_from_name(const char *name)
{
	if (name == NULL)
		return PAM_CAUSE_COUNT;
	for (int c = 0; c < PAM_CAUSE_COUNT; c++)
		if (strcmp(name, cause_names[c]) == 0)
			return (enum pam_trip_cause)c;
	return PAM_CAUSE_COUNT;
}

const char *pam_safety_state_name(enum pam_safety_state s)
{
	switch (s) {
	case PAM_SAFETY_NORMAL:
		return "normal";
	case PAM_SAFETY_TRIPPED:
		return "tripped";
	}
	return "unknown";
}

int pam_safety_actions_format(uint32_t actions, char *buf, size_t buflen)
{
	size_t len = 0;
	if (buflen > 0)
		buf[0] = '\0';
	for (size_t i = 0; i < ACTION_NAME_COUNT; i++) {
		if (!(actions & action_names[i].bit))
			continue;
		int n = snprintf(len < buflen ? buf + len : NULL, len < buflen ? buflen - len : 0,
				 "%s%s", len > 0 ? "," : "", action_names[i].name);
		if (n < 0)
			return -1;
		len += (size_t)n;
	}
	if (len == 0)
		return snprintf(buf, buflen, "none");
	return (int)len;
}

int pam_safety_actions_parse(const char *text, uint32_t *actions)
{
	uint32_t bits = 0;
	const char *p = text;

	if (text == NULL)
		return -1;
	for (;;) {
		while (*p == ' ' || *p == '\t')
			p++;
		const char *word = p;
		while (*p != '\0' && *p != ',' && *p != '+' && *p != ' ' && *p != '\t')
			p++;
		size_t n = (size_t)(p - word);
		while (*p == ' ' || *p == '\t')
			p++;
		if (n == 4 && strncmp(word, "none", 4) == 0) {
			/* "none" stands alone */
			if (bits != 0 || *p != '\0')
				return -1;
			*actions = 0;
			return 0;
		}
		size_t i;
		for (i = 0; i < ACTION_NAME_COUNT; i++)
			if (strlen(action_names[i].name) == n && strncmp(word, action_names[i].name, n) == 0)
				break;
		if (i == ACTION_NAME_COUNT)
			return -1;
		bits |= action_names[i].bit;
		if (*p == '\0')
			break;
		if (*p != ',' && *p != '+')
			return -1;
		p++;
	}
	*actions = bits;
	return 0;
}
