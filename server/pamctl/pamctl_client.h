/* pamctl_client.h - pamctl's one-shot verbs on libpamhil-client: a session
 * opened from pamctl's global options, the server awaited with pamctl's own
 * "no pamhild" line, and the client's status and SafetyEvent as the wire
 * types pamctl_json.h prints (the client's structs are the IDL's field for
 * field; pamctl_client.c asserts the layouts agree).
 */
#ifndef PAMCTL_CLIENT_H
#define PAMCTL_CLIENT_H

#include <pamhil/client.h>

#include "pamctl_session.h"

/* A session for opt (its timeout is every confirmed send's); NULL after one
 * line on stderr. */
struct pamhil_client *pamctl_client_open(const struct pamctl_opts *opt);
/* The same with the readers of pamhil_client_options.readers (0: the default). */
struct pamhil_client *pamctl_client_open_readers(const struct pamctl_opts *opt, uint32_t readers);
/* Wait up to --timeout for the rig's ServerStatus into *st (may be NULL).
 * PAMCTL_EXIT_OK, or PAMCTL_EXIT_NO_SERVER after pamctl's one line. */
int pamctl_client_wait_server(struct pamhil_client *c, const struct pamctl_opts *opt, pamhil_ServerStatus *st);
/* The newest ServerStatus with a seq above newer_than, waiting until the
 * monotonic time until_ns for it. true with it in *st, false at the deadline. */
bool pamctl_client_status_after(struct pamhil_client *c, uint64_t newer_than, int64_t until_ns,
				pamhil_ServerStatus *st);
/* "pamctl: no pamhild for rig N on DDS domain D within T s (WHAT); is it
 * running with ...?" on stderr: every verb's line for a missing server. */
void pamctl_print_no_server(const struct pamctl_opts *opt, const char *what);
/* "pamctl: WHAT: <the client's last error>" on stderr. */
void pamctl_client_fail(const struct pamhil_client *c, const char *what);

/* Whether the newest ServerStatus st and the newest SafetyEvent ev agree, so
 * that ev is the server's last event: every trip and every way out of
 * TRIPPED is one event, numbered from 1, so the last one's seq is 2 trips - 1
 * while tripped, 2 trips when normal, and it leads to the status's state. An
 * event missing (history not yet in) or newer than the status is a
 * disagreement: wait for more. No event and no trip agree; no status (NULL)
 * is nothing to judge by (true). */
bool pamctl_events_agree(const pamhil_ServerStatus *st, const pamhil_SafetyEvent *ev);

void pamctl_status_from_client(const struct pamhil_status *in, pamhil_ServerStatus *out);
void pamctl_event_from_client(const struct pamhil_safety_event *in, pamhil_SafetyEvent *out);

#endif /* PAMCTL_CLIENT_H */
