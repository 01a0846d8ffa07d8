/* pamctl_json.h - a small JSON writer (one object on one line) and the JSON
 * and text forms of ServerStatus and of the safety status that
 * `pamctl status` and `pamctl safety status` print. The keys are an
 * interface scripts rely on (docs/topics.md lists them).
 */
#ifndef PAMCTL_JSON_H
#define PAMCTL_JSON_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "pamhil.h"

#define PAMCTL_JSON_MAX_DEPTH 8

struct pamctl_json {
	FILE *f;
	int depth;
	bool need_comma[PAMCTL_JSON_MAX_DEPTH];
};

/* Opens the top-level object; pamctl_json_end() closes it with a newline. */
void pamctl_json_begin(struct pamctl_json *j, FILE *f);
void pamctl_json_end(struct pamctl_json *j);
/* "key": { ... } nested object; close with pamctl_json_close(). */
void pamctl_json_object(struct pamctl_json *j, const char *key);
void pamctl_json_close(struct pamctl_json *j);
/* Non-finite doubles are written as null (JSON has no NaN). */
void pamctl_json_double(struct pamctl_json *j, const char *key, double v);
void pamctl_json_u64(struct pamctl_json *j, const char *key, uint64_t v);
void pamctl_json_i64(struct pamctl_json *j, const char *key, int64_t v);
void pamctl_json_bool(struct pamctl_json *j, const char *key, bool v);
void pamctl_json_string(struct pamctl_json *j, const char *key, const char *s);
void pamctl_json_null(struct pamctl_json *j, const char *key);

/* `pamctl status --json`: one object, timing in microseconds. */
void pamctl_status_json(FILE *f, const pamhil_ServerStatus *st);
/* `pamctl status`: a few human-readable lines. */
void pamctl_status_text(FILE *f, const pamhil_ServerStatus *st);
/* `pamctl safety status --json`: keys state, cause, trips and last_event
 * (null when no SafetyEvent was received). */
void pamctl_safety_json(FILE *f, const pamhil_ServerStatus *st, const pamhil_SafetyEvent *ev);
void pamctl_safety_text(FILE *f, const pamhil_ServerStatus *st, const pamhil_SafetyEvent *ev);

#endif /* PAMCTL_JSON_H */
