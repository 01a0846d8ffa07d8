/* test_pamhil_json.c - the JSON of every pamhil type (idl/pamhil_json.h,
 * over the generated tables that tests/unit/idl checks): a message parses (jansson) with every
 * key in IDL order and every double back to the same bits, non-finite
 * doubles are null, 64-bit integers are exact, the JSON Schemas parse and
 * name the same properties; a buffer too small gives 0.
 */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>
#include <jansson.h>

#include "pamhil_json.h"

#define all pamhil_types
#define N_TYPES pamhil_type_count

/* the sample's fields from the parsed object, in order and exact */
static void check_object(const struct pamhil_type *ty, const unsigned char *p, json_t *o)
{
	assert_true(json_is_object(o));
	assert_int_equal(json_object_size(o), ty->n_fields);
	void *it = json_object_iter(o);
	for (unsigned i = 0; i < ty->n_fields; i++, it = json_object_iter_next(o, it)) {
		const struct pamhil_field *f = &ty->fields[i];
		assert_non_null(it);
		assert_string_equal(json_object_iter_key(it), f->name);
		json_t *v = json_object_iter_value(it);
		const unsigned char *m = p + f->offset;
		uint32_t u32;
		int32_t i32;
		int64_t i64;
		double d;
		bool b;
		if (f->count > 1 && f->kind == PAMHIL_KIND_U64) {
			assert_int_equal(json_array_size(v), f->count);
			for (unsigned k = 0; k < f->count; k++) {
				memcpy(&i64, m + 8 * k, 8);
				assert_int_equal(json_integer_value(json_array_get(v, k)), i64);
			}
			continue;
		}
		switch (f->kind) {
		case PAMHIL_KIND_U32: memcpy(&u32, m, 4); assert_int_equal(json_integer_value(v), u32); break;
		case PAMHIL_KIND_I32: memcpy(&i32, m, 4); assert_int_equal(json_integer_value(v), i32); break;
		case PAMHIL_KIND_U64:
		case PAMHIL_KIND_I64: memcpy(&i64, m, 8); assert_int_equal(json_integer_value(v), i64); break;
		case PAMHIL_KIND_F64:
			memcpy(&d, m, 8);
			if (!isfinite(d)) {
				assert_true(json_is_null(v));
			} else {
				assert_true(json_is_number(v));
				double back = json_number_value(v);
				assert_memory_equal(&back, &d, sizeof d); /* the same bits */
			}
			break;
		case PAMHIL_KIND_BOOL: memcpy(&b, m, sizeof b); assert_int_equal(json_is_true(v), b); break;
		case PAMHIL_KIND_STRUCT: check_object(f->type, m, v); break;
		case PAMHIL_KIND_STRING:
			assert_true(json_is_string(v));
			assert_string_equal(json_string_value(v), (const char *)m);
			break;
		}
	}
}

static const double tricky[] = {0.1, 1.0 / 3.0, 1e-300, -2.5e300, 4.9e-324, DBL_MAX, 123456.789,
				-1.0, 3.0, 0.30000000000000004, 2.220446049250313e-16};

/* every member a different value, doubles from the tricky ones, one NaN and one infinity */
static void fill(const struct pamhil_type *ty, unsigned char *p, unsigned seed)
{
	for (unsigned i = 0; i < ty->n_fields; i++) {
		const struct pamhil_field *f = &ty->fields[i];
		unsigned char *m = p + f->offset;
		uint32_t u32 = 4000000000u - i;
		int32_t i32 = -(int32_t)(i + seed);
		uint64_t u64 = 9000000000000000000ull + i; /* above 2^53, within int64 for jansson */
		int64_t i64 = -7000000000000000000ll - (int64_t)i;
		double d = i == 3 ? NAN : i == 5 ? -INFINITY : tricky[(i + seed) % (sizeof tricky / sizeof tricky[0])];
		bool b = (i + seed) % 2 == 0;
		if (f->count > 1 && f->kind == PAMHIL_KIND_U64) {
			for (unsigned k = 0; k < f->count; k++) {
				uint64_t v = 1000000000000ull * k + i;
				memcpy(m + 8 * k, &v, 8);
			}
			continue;
		}
		switch (f->kind) {
		case PAMHIL_KIND_U32: memcpy(m, &u32, 4); break;
		case PAMHIL_KIND_I32: memcpy(m, &i32, 4); break;
		case PAMHIL_KIND_U64: memcpy(m, &u64, 8); break;
		case PAMHIL_KIND_I64: memcpy(m, &i64, 8); break;
		case PAMHIL_KIND_F64: memcpy(m, &d, 8); break;
		case PAMHIL_KIND_BOOL: memcpy(m, &b, sizeof b); break;
		case PAMHIL_KIND_STRUCT: fill(f->type, m, seed + i); break;
		case PAMHIL_KIND_STRING: /* quotes, backslashes, control characters; seed 10: full length */
			memset(m, 0, f->size);
			if (seed == 10)
				memset(m, '"', f->size - 1);
			else
				snprintf((char *)m, f->size, "a\"b\\c\x01\n%u", seed);
			break;
		}
	}
}

static void test_messages_round_trip(void **state)
{
	(void)state;
	for (size_t t = 0; t < N_TYPES; t++) {
		for (unsigned seed = 0; seed < 11; seed++) {
			unsigned char sample[1024] = {0};
			char buf[PAMHIL_JSON_MESSAGE_MAX];
			assert_true(all[t]->size <= sizeof sample);
			fill(all[t], sample, seed);
			size_t n = pamhil_json_encode(all[t], sample, buf, sizeof buf);
			assert_true(n > 0);
			assert_int_equal(strlen(buf), n);
			assert_null(strchr(buf, ' '));
			json_error_t err;
			json_t *o = json_loads(buf, 0, &err);
			if (o == NULL)
				fail_msg("%s: %s in %s", all[t]->name, err.text, buf);
			check_object(all[t], sample, o);
			json_decref(o);
			/* one byte short of the text and its NUL: refused */
			assert_int_equal(pamhil_json_encode(all[t], sample, buf, n), 0);
			assert_int_equal(pamhil_json_encode(all[t], sample, buf, n + 1), n);
		}
	}
}

/* the writer of every JSON string: invalid UTF-8 (a surrogate, an
 * overlong, a stray byte) becomes \ufffd, so the message stays JSON */
static void test_bad_utf8_string(void **state)
{
	(void)state;
	pamhil_ServerStatus st = {0};
	snprintf(st.command_reason, sizeof st.command_reason, "a\xed\xa0\x80" "b\xc0\xaf" "c\xff" "d\xc3\xa9");
	char buf[PAMHIL_JSON_MESSAGE_MAX];
	assert_true(pamhil_json_encode(&pamhil_type_ServerStatus, &st, buf, sizeof buf) > 0);
	assert_non_null(strstr(buf, "\"command_reason\":\"a\\ufffd\\ufffd\\ufffdb\\ufffd\\ufffdc\\ufffdd\xc3\xa9\""));
	json_error_t err;
	json_t *o = json_loads(buf, 0, &err);
	assert_non_null(o);
	json_decref(o);
}

static void test_u64_exact(void **state)
{
	(void)state;
	pamhil_ValveCommand v = {.rig_id = 4294967295u, .seq = UINT64_MAX, .source_time_ns = INT64_MIN,
				 .mode = pamhil_VALVE_FILL, .u = -0.5};
	char buf[512];
	assert_true(pamhil_json_encode(&pamhil_type_ValveCommand, &v, buf, sizeof buf) > 0);
	assert_string_equal(buf, "{\"rig_id\":4294967295,\"seq\":18446744073709551615,"
				 "\"source_time_ns\":-9223372036854775808,\"mode\":2,\"u\":-0.5}");
}

static void test_schemas(void **state)
{
	(void)state;
	for (size_t t = 0; t < N_TYPES; t++) {
		char buf[16384];
		size_t n = pamhil_json_schema(all[t], buf, sizeof buf);
		assert_true(n > 0);
		json_error_t err;
		json_t *s = json_loads(buf, 0, &err);
		if (s == NULL)
			fail_msg("%s: %s", all[t]->name, err.text);
		assert_string_equal(json_string_value(json_object_get(s, "type")), "object");
		assert_string_equal(json_string_value(json_object_get(s, "title")), all[t]->scoped_name);
		json_t *props = json_object_get(s, "properties");
		assert_int_equal(json_object_size(props), all[t]->n_fields);
		void *it = json_object_iter(props);
		for (unsigned i = 0; i < all[t]->n_fields; i++, it = json_object_iter_next(props, it)) {
			const struct pamhil_field *f = &all[t]->fields[i];
			assert_string_equal(json_object_iter_key(it), f->name);
			json_t *p = json_object_iter_value(it);
			const char *type = json_string_value(json_object_get(p, "type"));
			if (f->kind == PAMHIL_KIND_F64)
				assert_string_equal(type, "number"); /* never a list: Foxglove refuses those */
			if (f->enum_use == PAMHIL_ENUM_VALUE) {
				/* named values: {const, title IDL constant, description wire name} */
				json_t *one = json_object_get(p, "oneOf");
				assert_int_equal(json_array_size(one), f->enumeration->n_values);
				json_t *e = json_array_get(one, 1);
				assert_int_equal(json_integer_value(json_object_get(e, "const")),
						 f->enumeration->values[1].value);
				assert_string_equal(json_string_value(json_object_get(e, "title")),
						    f->enumeration->values[1].idl_name);
				assert_string_equal(json_string_value(json_object_get(e, "description")),
						    f->enumeration->values[1].name);
			}
			if (f->enum_use == PAMHIL_ENUM_INDEX)
				assert_int_equal(json_array_size(json_object_get(p, "prefixItems")), f->count);
			if (f->kind == PAMHIL_KIND_STRUCT)
				assert_string_equal(type, "object");
		}
		assert_int_equal(json_array_size(json_object_get(s, "required")), all[t]->n_fields);
		json_decref(s);
		assert_int_equal(pamhil_json_schema(all[t], buf, 100), 0);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_messages_round_trip),
		cmocka_unit_test(test_u64_exact),
		cmocka_unit_test(test_bad_utf8_string),
		cmocka_unit_test(test_schemas),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
