/* safety_names.c - the text form of an action set ("damper,hold") in
 * config values. The cause and state names are generated from
 * idl/pamhil.idl (safety_names_gen.c, idl/gen_types.py).
 * RT-SAFE: no allocation, no I/O, no locks (static tables, snprintf).
 */
#include <stdio.h>
#include <string.h>

#include "safety_internal.h"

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
