/* pamhil_json.h - the pamhil types a recording carries as JSON, and their
 * JSON Schemas, from one table of fields per type: the MCAP recordings of
 * pamhild and pamctl (server/mcap) write these messages under these schemas
 * (schema encoding "jsonschema", message encoding "json"). A reader needs
 * no IDL parser: any JSON reader decodes a message, and Foxglove and
 * Lichtblick read the schema for their topic trees and plots.
 *
 * Every member of the IDL type is a property, in IDL order, named as in
 * the IDL. Doubles are printed %.17g, so that they read back to the same
 * double; a non-finite double (JSON has no NaN) is null, while the schema
 * keeps "type": "number" (Foxglove refuses a type list such as
 * ["number", "null"]). Enumerations (IDL constants) are integers with a
 * oneOf of {const, title}: viewers show the constant's name. 64-bit
 * integers are exact decimals in the file; a JavaScript reader that parses
 * with JSON.parse rounds those above 2^53 (pamctl's seqs, from CLOCK_REALTIME).
 */
#ifndef PAMHIL_JSON_H
#define PAMHIL_JSON_H

#include <stddef.h>

#include "pamhil.h"

enum pamhil_json_kind {
	PAMHIL_JSON_U32,
	PAMHIL_JSON_I32,
	PAMHIL_JSON_U64,
	PAMHIL_JSON_I64,
	PAMHIL_JSON_F64,
	PAMHIL_JSON_BOOL,
	PAMHIL_JSON_TIMING,    /* a pamhil_TimingStats (nested object) */
	PAMHIL_JSON_U64_ARRAY, /* uint64_t[count] */
	PAMHIL_JSON_STRING,    /* char[size], NUL-terminated (an IDL string<size - 1>) */
};

struct pamhil_json_field {
	const char *name;
	enum pamhil_json_kind kind;
	size_t offset, size;      /* of the member in the C type (idlc's) */
	unsigned count;           /* PAMHIL_JSON_U64_ARRAY: elements */
	const char *desc;         /* unit and meaning (NULL: none) */
	const char *const *enums; /* IDL constant names of 0, 1, 2, ..., NULL-terminated, or NULL */
};

struct pamhil_json_type {
	const char *name;  /* the IDL scoped name, "pamhil::PlantState": the MCAP schema name */
	const char *topic; /* the DDS topic name (idl/pamhil_topics.c) */
	size_t size;       /* sizeof the C type */
	const struct pamhil_json_field *fields;
	unsigned n_fields;
	const char *desc;
};

extern const struct pamhil_json_type pamhil_json_ValveCommand;
extern const struct pamhil_json_type pamhil_json_OperatorInput;
extern const struct pamhil_json_type pamhil_json_Disturbance;
extern const struct pamhil_json_type pamhil_json_PlantState;
extern const struct pamhil_json_type pamhil_json_SafetyEvent;
extern const struct pamhil_json_type pamhil_json_ServerStatus;
extern const struct pamhil_json_type pamhil_json_TimingStats;

/* enough for any of the types' messages (ServerStatus, the longest, is ~1.4 kB) */
#define PAMHIL_JSON_MESSAGE_MAX 4096

/* The JSON Schema (draft 2020-12) of t into buf (NUL-terminated): its
 * length, or 0 if cap is too small. */
size_t pamhil_json_schema(const struct pamhil_json_type *t, char *buf, size_t cap);
/* One sample of t (a pointer to the C type) as a JSON object into buf
 * (NUL-terminated), no white space: its length, or 0 if cap is too small. */
size_t pamhil_json_encode(const struct pamhil_json_type *t, const void *sample, char *buf, size_t cap);

#endif /* PAMHIL_JSON_H */
