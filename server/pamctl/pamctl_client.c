/* pamctl_client.c - pamctl's session on libpamhil-client (pamctl_client.h). */
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "pamctl_client.h"

/* The client's structs repeat the IDL's field for field, in order and
 * with the same C types, so a copy is a memcpy; these catch a drift. */
#define SAME_FIELD(a, b, f) _Static_assert(offsetof(a, f) == offsetof(b, f), #f " moved")
_Static_assert(sizeof(struct pamhil_status) == sizeof(pamhil_ServerStatus), "ServerStatus size");
SAME_FIELD(struct pamhil_status, pamhil_ServerStatus, rejected);
SAME_FIELD(struct pamhil_status, pamhil_ServerStatus, safety_trips);
SAME_FIELD(struct pamhil_status, pamhil_ServerStatus, command_reason);
SAME_FIELD(struct pamhil_status, pamhil_ServerStatus, residual_samples);
SAME_FIELD(struct pamhil_status, pamhil_ServerStatus, last_disturbance_seq);
_Static_assert(sizeof(struct pamhil_safety_event) == sizeof(pamhil_SafetyEvent), "SafetyEvent size");
SAME_FIELD(struct pamhil_safety_event, pamhil_SafetyEvent, actions);
SAME_FIELD(struct pamhil_safety_event, pamhil_SafetyEvent, bound);
SAME_FIELD(struct pamhil_safety_event, pamhil_SafetyEvent, fault_time_s);


void pamctl_status_from_client(const struct pamhil_status *in, pamhil_ServerStatus *out)
{
	memcpy(out, in, sizeof *out);
}

void pamctl_event_from_client(const struct pamhil_safety_event *in, pamhil_SafetyEvent *out)
{
	memcpy(out, in, sizeof *out);
}

struct pamhil_client *pamctl_client_open(const struct pamctl_opts *opt)
{
	return pamctl_client_open_readers(opt, 0);
}

struct pamhil_client *pamctl_client_open_readers(const struct pamctl_opts *opt, uint32_t readers)
{
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	o.readers = readers;
	o.domain = opt->domain;
	o.rig_id = opt->rig_id;
	o.security = opt->security;
	o.timeout_s = opt->timeout_s;
	char err[256];
	struct pamhil_client *c = pamhil_client_open(&o, err, sizeof err);
	if (c == NULL)
		fprintf(stderr, "pamctl: %s\n", err);
	return c;
}

void pamctl_print_no_server(const struct pamctl_opts *opt, const char *what)
{
	fprintf(stderr,
		"pamctl: no pamhild for rig %u on DDS domain %u within %.1f s (%s); "
		"is it running with --domain %u --rig-id %u?\n",
		opt->rig_id, opt->domain, opt->timeout_s, what, opt->domain, opt->rig_id);
}

int pamctl_client_wait_server(struct pamhil_client *c, const struct pamctl_opts *opt, pamhil_ServerStatus *st)
{
	struct pamhil_status got;
	if (pamhil_client_wait_server(c, opt->timeout_s, &got) != 0) {
		pamctl_print_no_server(opt, "no ServerStatus received");
		return PAMCTL_EXIT_NO_SERVER;
	}
	if (st != NULL)
		pamctl_status_from_client(&got, st);
	return PAMCTL_EXIT_OK;
}

bool pamctl_client_status_after(struct pamhil_client *c, uint64_t newer_than, int64_t until_ns,
				pamhil_ServerStatus *st)
{
	int64_t left_ns = until_ns - pamhil_monotonic_ns();
	struct pamhil_status got;
	if (pamhil_client_status_after(c, newer_than, left_ns > 0 ? (double)left_ns * 1e-9 : 0.0, &got) != 0)
		return false;
	pamctl_status_from_client(&got, st);
	return true;
}

void pamctl_client_fail(const struct pamhil_client *c, const char *what)
{
	fprintf(stderr, "pamctl: %s: %s\n", what, pamhil_client_error(c));
}

bool pamctl_events_agree(const pamhil_ServerStatus *st, const pamhil_SafetyEvent *ev)
{
	if (st == NULL)
		return true;
	if (st->safety_trips == 0)
		return ev == NULL;
	if (ev == NULL)
		return false;
	bool tripped = st->safety_state != pamhil_SAFETY_NORMAL;
	uint64_t last_seq = 2 * st->safety_trips - (tripped ? 1 : 0);
	return ev->seq == last_seq && ev->to_state == st->safety_state;
}
