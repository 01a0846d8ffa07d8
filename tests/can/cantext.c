/* cantext.c - parse and format candump -L frame text (see cantext.h). */
#include "cantext.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

static int hexval(int c)
{
	if (c >= '0' && c <= '9')
		return c - '0';
	c = tolower(c);
	if (c >= 'a' && c <= 'f')
		return c - 'a' + 10;
	return -1;
}

int cantext_parse(const char *text, struct canfd_frame *f)
{
	memset(f, 0, sizeof *f);
	const char *hash = strchr(text, '#');
	if (!hash)
		return -1;
	size_t idlen = (size_t)(hash - text);
	if (idlen != 3 && idlen != 8)
		return -1;
	canid_t id = 0;
	for (size_t i = 0; i < idlen; i++) {
		int v = hexval(text[i]);
		if (v < 0)
			return -1;
		id = id << 4 | (canid_t)v;
	}
	if (idlen == 8)
		id |= CAN_EFF_FLAG;
	f->can_id = id;
	const char *p = hash + 1;
	size_t max = CAN_MAX_DLEN;
	if (*p == '#') { /* CAN FD: one flags digit */
		int fl = hexval(p[1]);
		if (fl < 0)
			return -1;
		f->flags = (unsigned char)(fl | 0x04 /* CANFD_FDF */);
		p += 2;
		max = CANFD_MAX_DLEN;
	} else if (*p == 'R' || *p == 'r') {
		f->can_id |= CAN_RTR_FLAG;
		return 0;
	}
	size_t n = 0;
	while (*p) {
		if (*p == '.') {
			p++;
			continue;
		}
		int hi = hexval(p[0]), lo = p[1] ? hexval(p[1]) : -1;
		if (hi < 0 || lo < 0 || n >= max)
			return -1;
		f->data[n++] = (unsigned char)(hi << 4 | lo);
		p += 2;
	}
	f->len = (unsigned char)n;
	return 0;
}

void cantext_format(const struct canfd_frame *f, char *buf, size_t len)
{
	int o;
	if (f->can_id & CAN_EFF_FLAG)
		o = snprintf(buf, len, "%08X#", f->can_id & CAN_EFF_MASK);
	else
		o = snprintf(buf, len, "%03X#", f->can_id & CAN_SFF_MASK);
	if (f->can_id & CAN_RTR_FLAG) {
		snprintf(buf + o, len - (size_t)o, "R");
		return;
	}
	for (int i = 0; i < f->len && (size_t)o + 3 < len; i++)
		o += snprintf(buf + o, len - (size_t)o, "%02X", f->data[i]);
}
