/* pamhil_json.h - every pamhil type as JSON and its JSON Schema, walked from
 * the one description of the types (pamhil_types.h): the MCAP recordings of
 * pamhild and pamctl (server/mcap; schema encoding "jsonschema", message
 * encoding "json") and the bridge's channels write these messages under
 * these schemas. A reader needs no IDL parser: any JSON reader decodes a
 * message, and Foxglove and Lichtblick read the schema for their topic
 * trees and plots.
 *
 * Every member of the IDL type is a property, in IDL order, named as in
 * the IDL. Doubles are printed %.17g, so that they read back to the same
 * double; a non-finite double (JSON has no NaN) is null, while the schema
 * keeps "type": "number" (Foxglove refuses a type list such as
 * ["number", "null"]). Enumerated fields stay integers on the wire (plots
 * keep working); their schema has a oneOf of {const, title: the IDL
 * constant, description: the wire name}, so viewers show the name; an array
 * indexed by an enumeration (ServerStatus.rejected) names its items with
 * prefixItems the same way. Strings go through the one JSON string writer
 * (pamhil_text.h): invalid UTF-8 becomes U+FFFD. 64-bit integers are exact
 * decimals; a JavaScript reader that parses with JSON.parse rounds those
 * above 2^53 (pamctl's seqs, from CLOCK_REALTIME).
 */
#ifndef PAMHIL_JSON_H
#define PAMHIL_JSON_H

#include <stddef.h>

#include "pamhil_types.h"

/* enough for any of the types' messages (ServerStatus, the longest, is
 * ~1.4 kB; a ServerCommand's arg escaped as \ufffd at worst 1.6 kB) */
#define PAMHIL_JSON_MESSAGE_MAX 4096

/* The JSON Schema (draft 2020-12) of t into buf (NUL-terminated): its
 * length, or 0 if cap is too small. */
size_t pamhil_json_schema(const struct pamhil_type *t, char *buf, size_t cap);
/* One sample of t (a pointer to the C type) as a JSON object into buf
 * (NUL-terminated), no white space: its length, or 0 if cap is too small. */
size_t pamhil_json_encode(const struct pamhil_type *t, const void *sample, char *buf, size_t cap);

#endif /* PAMHIL_JSON_H */
