/* print_tables.c - the generated type and enum tables (idl/pamhil_types.h)
 * as the markdown of docs/topics.md's "Every field and every name" section;
 * test topics_doc diffs that section against this output
 * (tests/unit/idl/test_topics_doc.py --write rewrites it). */
#include <stdio.h>
#include <string.h>

#include "pamhil_types.h"

static const char *kind_name(const struct pamhil_field *f, char *buf, size_t len)
{
	static const char *const kinds[] = {
		[PAMHIL_KIND_U32] = "uint32", [PAMHIL_KIND_I32] = "int32",  [PAMHIL_KIND_U64] = "uint64",
		[PAMHIL_KIND_I64] = "int64",  [PAMHIL_KIND_F64] = "double", [PAMHIL_KIND_BOOL] = "bool",
	};
	if (f->kind == PAMHIL_KIND_STRING)
		snprintf(buf, len, "string<%zu>", f->size - 1);
	else if (f->kind == PAMHIL_KIND_STRUCT)
		snprintf(buf, len, "%s", f->type->name);
	else if (f->count > 1)
		snprintf(buf, len, "%s[%u]", kinds[f->kind], f->count);
	else
		snprintf(buf, len, "%s", kinds[f->kind]);
	return buf;
}

/* a table cell: '|' escaped */
static void cell(const char *s)
{
	for (; *s != '\0'; s++) {
		if (*s == '|')
			fputc('\\', stdout);
		fputc(*s, stdout);
	}
}

static const char *use_name(enum pamhil_enum_use u)
{
	switch (u) {
	case PAMHIL_ENUM_VALUE: return "";
	case PAMHIL_ENUM_BITS: return " bits";
	case PAMHIL_ENUM_INDEX: return " index";
	case PAMHIL_ENUM_NONE: break;
	}
	return "";
}

int main(void)
{
	char buf[64];
	for (unsigned t = 0; t < pamhil_type_count; t++) {
		const struct pamhil_type *ty = pamhil_types[t];
		printf("#### %s\n\n| field | type | unit | names | IDL comment |\n|---|---|---|---|---|\n",
		       ty->name);
		for (unsigned i = 0; i < ty->n_fields; i++) {
			const struct pamhil_field *f = &ty->fields[i];
			printf("| `%s`%s | %s | %s | ", f->name, f->key ? " (key)" : "",
			       kind_name(f, buf, sizeof buf), f->unit);
			if (f->enumeration != NULL)
				printf("`%s_*`%s", f->enumeration->prefix, use_name(f->enum_use));
			printf(" | ");
			cell(f->desc);
			printf(" |\n");
		}
		printf("\n");
	}
	for (unsigned e = 0; e < pamhil_enum_count; e++) {
		const struct pamhil_enum *en = pamhil_enums[e];
		printf("#### %s_*\n\n| value | IDL constant | name | IDL comment |\n|---|---|---|---|\n",
		       en->prefix);
		for (unsigned i = 0; i < en->n_values; i++) {
			printf("| %d | `%s` | `%s` | ", (int)en->values[i].value, en->values[i].idl_name,
			       en->values[i].name);
			cell(en->values[i].desc);
			printf(" |\n");
		}
		printf("\n");
	}
	return 0;
}
