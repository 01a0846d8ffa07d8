/* pamhil_json.c - the JSON Schema and message writers that walk the
 * generated type tables (see pamhil_json.h). */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "pamhil_json.h"
#include "pamhil_text.h"

struct out {
	char *p;
	size_t n, cap;
	bool ok;
};

static void put(struct out *o, const char *s, size_t n)
{
	if (!o->ok || o->n + n >= o->cap) {
		o->ok = false;
		return;
	}
	memcpy(o->p + o->n, s, n);
	o->n += n;
}

static void put_sink(void *ctx, const char *s, size_t n)
{
	put(ctx, s, n);
}

static void puts_(struct out *o, const char *s)
{
	put(o, s, strlen(s));
}

static void put_string_n(struct out *o, const char *s, size_t n)
{
	pamhil_json_write_string(s, n, put_sink, o);
}

static void put_string(struct out *o, const char *s)
{
	put_string_n(o, s, strlen(s));
}

static void put_u64(struct out *o, uint64_t v)
{
	char d[24];
	int i = (int)sizeof d;
	do {
		d[--i] = (char)('0' + v % 10);
		v /= 10;
	} while (v != 0);
	put(o, d + i, sizeof d - (size_t)i);
}

static void put_i64(struct out *o, int64_t v)
{
	if (v < 0) {
		put(o, "-", 1);
		put_u64(o, (uint64_t)0 - (uint64_t)v);
	} else {
		put_u64(o, (uint64_t)v);
	}
}

static void put_f64(struct out *o, double v)
{
	if (!isfinite(v)) {
		put(o, "null", 4);
		return;
	}
	char d[32];
	int n = snprintf(d, sizeof d, "%.17g", v);
	put(o, d, (size_t)n);
}

static void put_object(struct out *o, const struct pamhil_type *t, const unsigned char *p);

/* one element of kind k at m */
static void put_scalar(struct out *o, const struct pamhil_field *f, const unsigned char *m)
{
	uint32_t u32;
	int32_t i32;
	uint64_t u64;
	int64_t i64;
	double d;
	bool b;
	switch (f->kind) {
	case PAMHIL_KIND_U32: memcpy(&u32, m, 4); put_u64(o, u32); break;
	case PAMHIL_KIND_I32: memcpy(&i32, m, 4); put_i64(o, i32); break;
	case PAMHIL_KIND_U64: memcpy(&u64, m, 8); put_u64(o, u64); break;
	case PAMHIL_KIND_I64: memcpy(&i64, m, 8); put_i64(o, i64); break;
	case PAMHIL_KIND_F64: memcpy(&d, m, 8); put_f64(o, d); break;
	case PAMHIL_KIND_BOOL:
		memcpy(&b, m, sizeof b);
		puts_(o, b ? "true" : "false");
		break;
	case PAMHIL_KIND_STRUCT: put_object(o, f->type, m); break;
	case PAMHIL_KIND_STRING: put_string_n(o, (const char *)m, f->size); break;
	}
}

static void put_value(struct out *o, const struct pamhil_field *f, const unsigned char *p)
{
	const unsigned char *m = p + f->offset;
	if (f->count == 1 || f->kind == PAMHIL_KIND_STRING) {
		put_scalar(o, f, m);
		return;
	}
	size_t each = f->size / f->count;
	put(o, "[", 1);
	for (unsigned i = 0; i < f->count; i++) {
		if (i > 0)
			put(o, ",", 1);
		put_scalar(o, f, m + each * i);
	}
	put(o, "]", 1);
}

/* "name": of a field: IDL identifiers need no escaping */
static void put_key(struct out *o, const char *name)
{
	put(o, "\"", 1);
	puts_(o, name);
	put(o, "\":", 2);
}

static void put_object(struct out *o, const struct pamhil_type *t, const unsigned char *p)
{
	put(o, "{", 1);
	for (unsigned i = 0; i < t->n_fields; i++) {
		if (i > 0)
			put(o, ",", 1);
		put_key(o, t->fields[i].name);
		put_value(o, &t->fields[i], p);
	}
	put(o, "}", 1);
}

static size_t finish(struct out *o)
{
	if (!o->ok || o->n >= o->cap) {
		if (o->cap > 0)
			o->p[0] = '\0';
		return 0;
	}
	o->p[o->n] = '\0';
	return o->n;
}

size_t pamhil_json_encode(const struct pamhil_type *t, const void *sample, char *buf, size_t cap)
{
	struct out o = {.p = buf, .cap = cap, .ok = true};
	put_object(&o, t, sample);
	return finish(&o);
}

/* ---- the schema ---- */

static void put_schema_object(struct out *o, const struct pamhil_type *t, bool top);

/* {"const":0,"title":"CAUSE_NONE","description":"none"}, ... */
static void put_named_values(struct out *o, const struct pamhil_enum *e, bool with_const)
{
	for (unsigned i = 0; i < e->n_values; i++) {
		if (i > 0)
			put(o, ",", 1);
		put(o, "{", 1);
		if (with_const) {
			puts_(o, "\"const\":");
			put_i64(o, e->values[i].value);
			put(o, ",", 1);
		} else {
			puts_(o, "\"type\":\"integer\",\"minimum\":0,");
		}
		puts_(o, "\"title\":");
		put_string(o, e->values[i].idl_name);
		puts_(o, ",\"description\":");
		put_string(o, e->values[i].name);
		put(o, "}", 1);
	}
}

/* "unit, meaning", and for a bit set its bits' names */
static void put_description(struct out *o, const struct pamhil_field *f)
{
	if (f->unit[0] == '\0' && f->desc[0] == '\0' && f->enum_use != PAMHIL_ENUM_BITS)
		return;
	char d[512];
	size_t n = (size_t)snprintf(d, sizeof d, "%s%s%s", f->unit, f->unit[0] && f->desc[0] ? ", " : "",
				    f->desc);
	if (f->enum_use == PAMHIL_ENUM_BITS) {
		/* ACTION_* are bits themselves; FAULT_* are bit numbers */
		bool numbers = strstr(f->desc, "1 <<") != NULL;
		for (unsigned i = 0; i < f->enumeration->n_values && n < sizeof d; i++) {
			const struct pamhil_enum_value *v = &f->enumeration->values[i];
			n += (size_t)snprintf(d + n, sizeof d - n, "%s%lld %s", i ? ", " : ": ",
					      numbers ? 1LL << v->value : (long long)v->value, v->name);
		}
	}
	puts_(o, ",\"description\":");
	put_string(o, d);
}

static void put_field_schema(struct out *o, const struct pamhil_field *f)
{
	static const char *const types[] = {
		[PAMHIL_KIND_U32] = "integer", [PAMHIL_KIND_I32] = "integer",
		[PAMHIL_KIND_U64] = "integer", [PAMHIL_KIND_I64] = "integer",
		[PAMHIL_KIND_F64] = "number",  [PAMHIL_KIND_BOOL] = "boolean",
		[PAMHIL_KIND_STRING] = "string",
	};
	if (f->kind == PAMHIL_KIND_STRUCT && f->count == 1) {
		put_schema_object(o, f->type, false);
		return;
	}
	put(o, "{", 1);
	bool array = f->count > 1 && f->kind != PAMHIL_KIND_STRING;
	if (array) {
		puts_(o, "\"type\":\"array\",");
		if (f->enum_use == PAMHIL_ENUM_INDEX) {
			puts_(o, "\"prefixItems\":[");
			put_named_values(o, f->enumeration, false);
			puts_(o, "],");
		}
		puts_(o, "\"items\":{\"type\":");
		put_string(o, types[f->kind]);
		if (f->kind == PAMHIL_KIND_U32 || f->kind == PAMHIL_KIND_U64)
			puts_(o, ",\"minimum\":0");
		puts_(o, "},\"minItems\":");
		put_u64(o, f->count);
		puts_(o, ",\"maxItems\":");
		put_u64(o, f->count);
	} else {
		puts_(o, "\"type\":");
		put_string(o, types[f->kind]);
		if (f->kind == PAMHIL_KIND_U32 || f->kind == PAMHIL_KIND_U64)
			puts_(o, ",\"minimum\":0");
		if (f->kind == PAMHIL_KIND_STRING) {
			puts_(o, ",\"maxLength\":");
			put_u64(o, f->size - 1);
		}
	}
	put_description(o, f);
	if (f->enum_use == PAMHIL_ENUM_VALUE) {
		puts_(o, ",\"oneOf\":[");
		put_named_values(o, f->enumeration, true);
		put(o, "]", 1);
	}
	put(o, "}", 1);
}

static void put_schema_object(struct out *o, const struct pamhil_type *t, bool top)
{
	puts_(o, top ? "{\"$schema\":\"https://json-schema.org/draft/2020-12/schema\",\"title\":"
		     : "{\"title\":");
	put_string(o, t->scoped_name);
	if (t->desc[0] != '\0') {
		puts_(o, ",\"description\":");
		put_string(o, t->desc);
	}
	puts_(o, ",\"type\":\"object\",\"properties\":{");
	for (unsigned i = 0; i < t->n_fields; i++) {
		if (i > 0)
			put(o, ",", 1);
		put_string(o, t->fields[i].name);
		put(o, ":", 1);
		put_field_schema(o, &t->fields[i]);
	}
	puts_(o, "},\"required\":[");
	for (unsigned i = 0; i < t->n_fields; i++) {
		if (i > 0)
			put(o, ",", 1);
		put_string(o, t->fields[i].name);
	}
	puts_(o, "],\"additionalProperties\":false}");
}

size_t pamhil_json_schema(const struct pamhil_type *t, char *buf, size_t cap)
{
	struct out o = {.p = buf, .cap = cap, .ok = true};
	put_schema_object(&o, t, true);
	return finish(&o);
}
