/* client_oneshot.c - one fresh libpamhil-client session that sends one
 * one-shot sample and exits: what tests/client/test_oneshot.py runs 100
 * times in a row to show that none is lost to discovery.
 *
 *   client_oneshot [--domain N] [--rig-id N] disturb LOAD_KG   (sim: FAULT_LOAD_CHANGE, confirmed
 *                                                             by its echo, then seen in a PlantState)
 *   client_oneshot ... step                                   (lockstep: one period)
 *   client_oneshot ... status                                 (periods and rejected[], JSON)
 * One JSON line; exit 0 when the sample was confirmed (and applied).
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <pamhil/client.h>

static int fail(struct pamhil_client *c, const char *what)
{
	printf("{\"confirmed\": false, \"what\": \"%s\"}\n", what);
	fprintf(stderr, "client_oneshot: %s: %s\n", what, pamhil_client_error(c));
	pamhil_client_close(c);
	return 1;
}

int main(int argc, char **argv)
{
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	o.timeout_s = 20.0; /* a loaded machine: discovery may take seconds */
	int i = 1;
	for (; i + 1 < argc && argv[i][0] == '-'; i += 2) {
		if (!strcmp(argv[i], "--domain"))
			o.domain = (uint32_t)strtoul(argv[i + 1], NULL, 0);
		else if (!strcmp(argv[i], "--rig-id"))
			o.rig_id = (uint32_t)strtoul(argv[i + 1], NULL, 0);
	}
	if (i >= argc) {
		fprintf(stderr, "usage: client_oneshot [--domain N] [--rig-id N] disturb LOAD_KG | step | status\n");
		return 2;
	}
	char err[256];
	struct pamhil_client *c = pamhil_client_open(&o, err, sizeof err);
	if (c == NULL) {
		fprintf(stderr, "client_oneshot: %s\n", err);
		return 1;
	}
	struct pamhil_status st;
	if (pamhil_client_wait_server(c, o.timeout_s, &st) != 0)
		return fail(c, "wait_server");
	struct pamhil_state s;
	if (!strcmp(argv[i], "disturb") && i + 1 < argc) {
		double kg = strtod(argv[i + 1], NULL);
		if (pamhil_client_disturb(c, PAMHIL_FAULT_LOAD_CHANGE, -1.0, kg, 0) != 0)
			return fail(c, "disturb");
		/* applied: a state carries the load (sim: the next period) */
		do {
			if (pamhil_client_latest(c, o.timeout_s, &s) != 0)
				return fail(c, "latest");
		} while (s.load_kg != kg);
		printf("{\"confirmed\": true, \"load_kg\": %.17g, \"period\": %" PRIu64 ", \"resends\": %" PRIu64 "}\n",
		       s.load_kg, s.seq, pamhil_client_resends(c));
	} else if (!strcmp(argv[i], "step")) {
		if (pamhil_client_step(c, 1, &s) != 0)
			return fail(c, "step");
		printf("{\"confirmed\": true, \"period\": %" PRIu64 ", \"resends\": %" PRIu64 "}\n", s.seq,
		       pamhil_client_resends(c));
	} else if (!strcmp(argv[i], "status")) {
		/* a status published after this session started: the one in
		 * hand may be from before the last client's sample */
		uint64_t first = st.seq;
		for (int k = 0; k < 500 && st.seq <= first + 1; k++) {
			nanosleep(&(struct timespec){.tv_nsec = 10000000}, NULL);
			if (pamhil_client_status(c, o.timeout_s, &st) != 0)
				return fail(c, "status");
		}
		uint64_t rejected = 0;
		for (int k = 0; k < PAMHIL_REJECT_COUNT; k++)
			rejected += st.rejected[k];
		printf("{\"periods\": %" PRIu64 ", \"rejected_total\": %" PRIu64 ", \"last_disturbance_seq\": %" PRIu64
		       "}\n", st.periods, rejected, st.last_disturbance_seq);
	} else {
		fprintf(stderr, "client_oneshot: unknown verb %s\n", argv[i]);
		pamhil_client_close(c);
		return 2;
	}
	pamhil_client_close(c);
	return 0;
}
