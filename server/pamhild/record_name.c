/* record_name.c - the file name of a RECORD_START (see record_name.h). */
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "record_name.h"

#define BLACKBOX_PREFIX "blackbox-"

void record_name_printable(const char *name, char *out, size_t cap)
{
	size_t i = 0;
	if (cap == 0)
		return;
	for (; name[i] != '\0' && i + 1 < cap; i++) {
		unsigned char c = (unsigned char)name[i];
		out[i] = c >= 0x20 && c < 0x7f ? (char)c : '?';
	}
	out[i] = '\0';
}

static bool name_char(unsigned char c)
{
	return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
	       c == '_' || c == '-' || c == '+';
}

static bool ends_with(const char *s, size_t n, const char *suffix)
{
	size_t k = strlen(suffix);
	return n > k && strcasecmp(s + n - k, suffix) == 0;
}

static bool refuse(char *msg, size_t len, const char *name, const char *why)
{
	char shown[48];
	record_name_printable(name, shown, sizeof shown);
	snprintf(msg, len, "ServerCommand.arg = \"%s%s\": %s", shown, strlen(name) >= sizeof shown ? "..." : "",
		 why);
	return false;
}

bool record_name_check(const char *name, char *msg, size_t len)
{
	size_t n = strnlen(name, RECORD_NAME_MAX + 1);
	if (n == 0)
		return refuse(msg, len, name, "RECORD_START needs a file name (1.." RECORD_NAME_MAX_S " bytes)");
	if (n > RECORD_NAME_MAX)
		return refuse(msg, len, name, "longer than " RECORD_NAME_MAX_S " bytes");
	for (size_t i = 0; i < n; i++) {
		unsigned char c = (unsigned char)name[i];
		if (c == '/') {
			return refuse(msg, len, name,
				      "a file name in [log] record_dir, not a path: no '/'");
		}
		if (!name_char(c)) {
			char why[96];
			snprintf(why, sizeof why, "byte %zu (0x%02x) is not a letter, digit, '.', '_', '-' or '+'",
				 i + 1, c);
			return refuse(msg, len, name, why);
		}
	}
	if (name[0] == '.')
		return refuse(msg, len, name, "must not start with '.' (no '.', '..' or hidden file)");
	if (strstr(name, "..") != NULL)
		return refuse(msg, len, name, "must not hold '..'");
	if (strncmp(name, BLACKBOX_PREFIX, strlen(BLACKBOX_PREFIX)) == 0)
		return refuse(msg, len, name, "names starting with 'blackbox-' are the black box's");
	if (!ends_with(name, n, ".csv") && !ends_with(name, n, ".mcap"))
		return refuse(msg, len, name, "must end in .csv or .mcap after at least one character");
	return true;
}
