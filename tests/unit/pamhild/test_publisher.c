/* test_publisher.c - what the publisher thread makes of the RT thread's
 * messages and counters (publisher.h): ServerStatus from rt_stats and the
 * comms counters (superseded = the RT thread's + the unseen gaps, one
 * rejected[] entry per REJECT_* cause), PlantState and SafetyEvent with
 * gauge pressures, the safety transition's log line, the StepReply, and the
 * recording requests in [log] record_dir (start, a second start refused,
 * stop, stop with none open, an existing file and a symbolic link refused,
 * a --record recording kept, no record_dir) and their answers. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include "pamhil_recording.h"
#include "publisher.h"

#define P_ATM 101325.0

static bool near(double a, double b)
{
	return fabs(a - b) <= 1e-12 * (fabs(b) + 1.0);
}

static void test_status(void **state)
{
	(void)state;
	struct server *s = calloc(1, sizeof *s);
	assert_non_null(s);
	s->cfg.rig_id = 3;
	s->cfg.rate_hz = 1000.0;
	s->cfg.mode = HIL_MODE_LOCKSTEP;
	s->start_mono_ns = INT64_C(2000000000);
	timing_hist_init(&s->stats.wake);
	timing_hist_init(&s->stats.compute);
	timing_hist_add(&s->stats.wake, 10000);
	timing_hist_add(&s->stats.compute, 3000);
	atomic_store(&s->stats.t_sim_ns, INT64_C(1500000000));
	atomic_store(&s->stats.periods, 1500);
	atomic_store(&s->stats.overruns, 4);
	atomic_store(&s->stats.missed_periods, 9);
	atomic_store(&s->stats.commands_applied, 1400);
	atomic_store(&s->stats.commands_superseded, 20);
	atomic_store(&s->commands_unseen, 5);
	atomic_store(&s->stats.safety_state, 1);
	atomic_store(&s->stats.safety_cause, 2);
	atomic_store(&s->stats.safety_trips, 1);
	atomic_store(&s->stats.rt_granted, true);
	atomic_store(&s->stats.states_dropped, 6);
	atomic_store(&s->last_disturbance_seq, 123456789);
	for (int i = 0; i < pamhil_REJECT_COUNT; i++)
		atomic_store(&s->rejected[i], (uint64_t)(100 + i));

	pamhil_ServerStatus m;
	memset(&m, 0x5a, sizeof m);
	s->reference_replayed = true;
	struct command_answer ans = {.seq = 77, .status = -pamhil_REJECT_SERVER_COMMAND - 1, .reason = "why"};
	publisher_fill_status(&m, s, 42, INT64_C(12000000000), true, &ans);
	assert_true(m.reference_replayed);
	assert_int_equal(m.command_seq, 77);
	assert_int_equal(m.command_status, -pamhil_REJECT_SERVER_COMMAND - 1);
	assert_string_equal(m.command_reason, "why");
	assert_int_equal(m.last_disturbance_seq, 123456789);
	assert_int_equal(m.rig_id, 3);
	assert_int_equal(m.seq, 42);
	assert_true(m.rate_hz == 1000.0);
	assert_int_equal(m.mode, pamhil_MODE_LOCKSTEP);
	assert_true(near(m.uptime_s, 10.0));
	assert_true(near(m.t_sim_s, 1.5));
	assert_int_equal(m.periods, 1500);
	assert_int_equal(m.overruns, 4);
	assert_int_equal(m.missed_periods, 9);
	assert_int_equal(m.commands_applied, 1400);
	assert_int_equal(m.commands_superseded, 25);
	_Static_assert(sizeof m.rejected / sizeof m.rejected[0] == pamhil_REJECT_COUNT, "rejected[]");
	for (int i = 0; i < pamhil_REJECT_COUNT; i++)
		assert_int_equal(m.rejected[i], 100 + i);
	assert_int_equal(m.safety_state, 1);
	assert_int_equal(m.safety_cause, 2);
	assert_int_equal(m.safety_trips, 1);
	assert_true(m.rt_scheduling);
	assert_true(m.recording);
	assert_int_equal(m.states_dropped, 6);
	/* lockstep, no --security: neither secured nor open by insecure = true */
	assert_false(m.secured);
	assert_false(m.insecure);
	s->cfg.insecure = true; /* insecure = true matters in rig mode only */
	publisher_fill_status(&m, s, 43, INT64_C(12000000000), true, NULL);
	assert_false(m.insecure);
	s->cfg.mode = HIL_MODE_RIG;
	publisher_fill_status(&m, s, 44, INT64_C(12000000000), true, NULL);
	assert_true(m.insecure);
	assert_false(m.secured);
	snprintf(s->cfg.security, sizeof s->cfg.security, "k/rig1");
	publisher_fill_status(&m, s, 45, INT64_C(12000000000), true, NULL);
	assert_true(m.secured);
	assert_false(m.insecure);
	s->cfg.mode = HIL_MODE_LOCKSTEP;
	s->cfg.insecure = false;
	s->cfg.security[0] = '\0';
	publisher_fill_status(&m, s, 42, INT64_C(12000000000), true, NULL);
	/* one sample each: min = max, within a bucket's width (3 %) */
	assert_true(m.wake_latency.min_us > 9.6 && m.wake_latency.max_us < 10.4);
	assert_true(m.compute.p99_us > 2.8 && m.compute.p99_us < 3.2);

	publisher_fill_status(&m, s, 43, s->start_mono_ns, false, NULL);
	assert_true(m.uptime_s == 0.0);
	assert_int_equal(m.command_seq, 0); /* no command yet */
	assert_int_equal(m.command_status, 0);
	assert_string_equal(m.command_reason, "");
	assert_false(m.recording);
	free(s);
}

static void test_state(void **state)
{
	(void)state;
	struct hil_sample x = {.period = 77, .t_s = 0.077, .t_mono_ns = 123, .x_m = 0.1, .p_Pa = P_ATM + 250000.0,
			       .valve_mode = 3, .valve_u = -0.25, .safety_state = 1, .last_valve_seq = 70,
			       .last_operator_seq = 60, .faults = 5, .measured = true, .residual_x_m = 0.002,
			       .residual_p_Pa = 3000.0, .load_kg = 12.5, .damper_engaged = true};
	pamhil_PlantState m;
	memset(&m, 0x5a, sizeof m);
	publisher_fill_state(&m, &x, 9, P_ATM);
	assert_int_equal(m.rig_id, 9);
	assert_int_equal(m.seq, 77);
	assert_true(m.t_sim_s == 0.077);
	assert_int_equal(m.t_mono_ns, 123);
	assert_true(m.x_m == 0.1);
	assert_true(m.pressure_MPa_gauge == 0.25);
	assert_int_equal(m.valve_mode, 3);
	assert_true(m.valve_u == -0.25);
	assert_true(m.damper_engaged);
	assert_int_equal(m.last_valve_seq, 70);
	assert_int_equal(m.last_operator_seq, 60);
	assert_int_equal(m.faults, 5);
	assert_true(m.measured);
	assert_true(m.residual_x_m == 0.002);
	assert_true(m.residual_pressure_MPa == 0.003);
	assert_true(m.load_kg == 12.5);
	assert_true(m.a_m_s2 == 0.0); /* what the sample does not set is 0, not left over */
}

static struct rt_msg trip(void)
{
	struct rt_msg msg = {.kind = RT_MSG_EVENT};
	msg.u.event.ev = (struct pam_safety_event){
		.period = 1234, .t_s = 1.234, .from = PAM_SAFETY_NORMAL, .to = PAM_SAFETY_TRIPPED,
		.cause = PAM_CAUSE_OVERSPEED, .actions = PAM_ACTION_DAMPER | PAM_ACTION_VALVE_HOLD,
		.arm_velocity_m_s = 1.5, .p_Pa = P_ATM + 100000.0, .load_estimate_kg = 20.0,
		.value = 1.5, .bound = 1.2};
	msg.u.event.faults = 2;
	msg.u.event.fault_time_s = 1.0;
	msg.u.event.t_mono_ns = 999;
	return msg;
}

static void test_event(void **state)
{
	(void)state;
	struct rt_msg msg = trip();
	pamhil_SafetyEvent m;
	publisher_fill_event(&m, &msg, 4, 2, P_ATM);
	assert_int_equal(m.rig_id, 4);
	assert_int_equal(m.seq, 2);
	assert_int_equal(m.period, 1234);
	assert_true(m.t_sim_s == 1.234);
	assert_int_equal(m.t_mono_ns, 999);
	assert_int_equal(m.from_state, pamhil_SAFETY_NORMAL);
	assert_int_equal(m.to_state, pamhil_SAFETY_TRIPPED);
	assert_int_equal(m.cause, PAM_CAUSE_OVERSPEED);
	assert_int_equal(m.actions, PAM_ACTION_DAMPER | PAM_ACTION_VALVE_HOLD);
	assert_true(m.arm_velocity_m_s == 1.5);
	assert_true(m.pressure_MPa_gauge == 0.1);
	assert_true(m.load_estimate_kg == 20.0);
	assert_true(m.detail == 1.5);
	assert_true(m.bound == 1.2);
	assert_int_equal(m.faults, 2);
	assert_true(m.fault_time_s == 1.0);

	char line[320];
	publisher_format_event(line, sizeof line, &msg.u.event.ev);
	assert_string_equal(line, "safety normal -> tripped: overspeed at t = 1.2340 s (period 1234): "
				  "value 1.5, bound 1.2; actions damper,hold");
	msg.u.event.ev = (struct pam_safety_event){.period = 2000, .t_s = 2.0, .from = PAM_SAFETY_TRIPPED,
						   .to = PAM_SAFETY_NORMAL, .cause = PAM_CAUSE_NONE};
	publisher_format_event(line, sizeof line, &msg.u.event.ev);
	assert_string_equal(line, "safety tripped -> normal: none at t = 2.0000 s (period 2000): "
				  "value 0, bound 0; actions none");
	char small[16];
	publisher_format_event(small, sizeof small, &msg.u.event.ev);
	assert_string_equal(small, "safety tripped ");
}

static void test_step_reply(void **state)
{
	(void)state;
	struct rt_msg msg = {.kind = RT_MSG_STEP_REPLY};
	msg.u.step.seq = 5;
	msg.u.step.period = 500;
	msg.u.step.t_s = 0.5;
	msg.u.step.status = -11;
	pamhil_StepReply m;
	publisher_fill_step_reply(&m, &msg, 6);
	assert_int_equal(m.rig_id, 6);
	assert_int_equal(m.seq, 5);
	assert_int_equal(m.period, 500);
	assert_true(m.t_sim_s == 0.5);
	assert_int_equal(m.status, -11);
}

static long file_size(const char *path)
{
	FILE *f = fopen(path, "r");
	if (f == NULL)
		return -1;
	fseek(f, 0, SEEK_END);
	long n = ftell(f);
	fclose(f);
	return n;
}

/* the bytes of a recording's header line (the CSV schema of idl/) */
static long header_size(void)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	assert_non_null(f);
	pamhil_recording_write_header(f);
	fclose(f);
	free(buf);
	return (long)len;
}

/* a server whose [log] record_dir is a fresh directory, opened as at start-up */
static struct server *server_with_dir(char *dir)
{
	struct server *s = calloc(1, sizeof *s);
	assert_non_null(s);
	assert_non_null(mkdtemp(dir));
	snprintf(s->cfg.record_dir, sizeof s->cfg.record_dir, "%s", dir);
	s->record_dirfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	assert_true(s->record_dirfd >= 0);
	return s;
}

static struct rec_request start_of(const char *name, uint64_t seq)
{
	struct rec_request rq = {.seq = seq, .kind = REC_REQ_START};
	snprintf(rq.name, sizeof rq.name, "%s", name);
	return rq;
}

static void assert_refused(const struct command_answer *a, uint64_t seq, const char *part)
{
	assert_int_equal(a->seq, seq);
	assert_int_equal(a->status, -pamhil_REJECT_SERVER_COMMAND - 1);
	if (strstr(a->reason, part) == NULL)
		fail_msg("reason '%s' lacks '%s'", a->reason, part);
}

static void test_recording_requests(void **state)
{
	(void)state;
	char dir[] = "/tmp/pamhil-test-publisher-XXXXXX";
	struct server *s = server_with_dir(dir);
	char a[128], b[128];
	snprintf(a, sizeof a, "%s/a.csv", dir);
	snprintf(b, sizeof b, "%s/b.csv", dir);
	struct recorder rec = {0};
	struct rec_request stop = {.seq = 1, .kind = REC_REQ_STOP};
	struct command_answer ans;

	publisher_recording_request(s, &rec, &stop, &ans); /* none open: done, nothing else */
	assert_false(recorder_active(&rec));
	assert_int_equal(ans.seq, 1);
	assert_int_equal(ans.status, 0);
	assert_string_equal(ans.reason, "");

	struct rec_request start = start_of("a.csv", 2);
	publisher_recording_request(s, &rec, &start, &ans);
	assert_int_equal(ans.seq, 2);
	assert_int_equal(ans.status, 0);
	assert_true(recorder_active(&rec));
	assert_string_equal(rec.path, a);
	assert_int_equal(rec.rows, 0);
	struct stat st;
	assert_int_equal(stat(a, &st), 0);
	assert_int_equal(st.st_mode & 07777, 0640);

	/* a second start is refused: the first keeps recording, nothing new is created */
	start = start_of("b.csv", 3);
	publisher_recording_request(s, &rec, &start, &ans);
	assert_refused(&ans, 3, "a recording is running: a.csv (RECORD_START); RECORD_STOP first");
	assert_true(recorder_active(&rec));
	assert_string_equal(rec.path, a);
	assert_int_equal(access(b, F_OK), -1);
	assert_int_equal(atomic_load(&s->rejected[pamhil_REJECT_SERVER_COMMAND]), 1);

	stop.seq = 4;
	publisher_recording_request(s, &rec, &stop, &ans);
	assert_false(recorder_active(&rec));
	assert_int_equal(ans.status, 0);
	assert_int_equal(file_size(a), header_size());

	/* an existing file: refused, left as it is */
	start = start_of("a.csv", 5);
	publisher_recording_request(s, &rec, &start, &ans);
	assert_refused(&ans, 5, "exists");
	assert_false(recorder_active(&rec));
	assert_int_equal(file_size(a), header_size());

	/* a symbolic link: refused, its target not created */
	char link[160], target[160];
	snprintf(link, sizeof link, "%s/link.csv", dir);
	snprintf(target, sizeof target, "%s/target.csv", dir);
	assert_int_equal(symlink(target, link), 0);
	start = start_of("link.csv", 6);
	publisher_recording_request(s, &rec, &start, &ans);
	assert_refused(&ans, 6, "symbolic link");
	assert_int_equal(access(target, F_OK), -1);

	/* --record's recording is not ended by a RECORD_START; RECORD_STOP ends it */
	char msg[256];
	assert_int_equal(recorder_open(&rec, b, msg, sizeof msg), 0);
	start = start_of("c.csv", 7);
	publisher_recording_request(s, &rec, &start, &ans);
	assert_refused(&ans, 7, "a recording is running: b.csv (--record); RECORD_STOP first");
	assert_true(recorder_active(&rec));
	stop.seq = 8;
	publisher_recording_request(s, &rec, &stop, &ans);
	assert_false(recorder_active(&rec));
	assert_int_equal(atomic_load(&s->rejected[pamhil_REJECT_SERVER_COMMAND]), 4);

	/* answered by the comms thread: passed on as it is */
	struct rec_request said = {.seq = 9, .kind = REC_REQ_ANSWER, .status = -9, .reason = "full"};
	publisher_recording_request(s, &rec, &said, &ans);
	assert_int_equal(ans.seq, 9);
	assert_int_equal(ans.status, -9);
	assert_string_equal(ans.reason, "full");

	/* a path that did not pass the comms thread's check: refused here too */
	start = start_of("../escape.csv", 11);
	publisher_recording_request(s, &rec, &start, &ans);
	assert_refused(&ans, 11, "not a path");
	assert_false(recorder_active(&rec));

	/* no record directory */
	close(s->record_dirfd);
	s->record_dirfd = -1;
	start = start_of("d.csv", 12);
	publisher_recording_request(s, &rec, &start, &ans);
	assert_refused(&ans, 12, "set [log] record_dir");

	unlink(a);
	unlink(b);
	unlink(link);
	rmdir(dir);
	free(s);
}

/* the extension chooses: .mcap (any case) is MCAP, its PlantStates through
 * recorder_put, CSV rows not written; the file ends in the MCAP magic */
static void test_recording_mcap(void **state)
{
	(void)state;
	char dir[] = "/tmp/pamhil-test-publisher-XXXXXX";
	struct server *s = server_with_dir(dir);
	char m[128], c[128];
	snprintf(m, sizeof m, "%s/run.MCAP", dir);
	snprintf(c, sizeof c, "%s/run.csv", dir);
	struct recorder rec = {0};
	struct command_answer ans;
	struct rec_request start = start_of("run.MCAP", 1), stop = {.seq = 2, .kind = REC_REQ_STOP};
	publisher_recording_request(s, &rec, &start, &ans);
	assert_int_equal(ans.status, 0);
	assert_true(recorder_active(&rec));
	assert_true(recorder_is_mcap(&rec));
	struct stat st;
	assert_int_equal(stat(m, &st), 0);
	assert_int_equal(st.st_mode & 07777, 0640);
	struct hil_sample x = {.period = 1, .t_s = 0.001, .t_mono_ns = 5000000};
	recorder_write(&rec, &x, 101325.0); /* CSV only: nothing */
	pamhil_PlantState ps = {.rig_id = 1, .seq = 1, .t_sim_s = 0.001, .t_mono_ns = 5000000};
	recorder_put(&rec, PAMHIL_MCAP_PLANT_STATE, &ps, ps.t_mono_ns, ps.t_mono_ns);
	assert_int_equal(rec.rows, 1);
	publisher_recording_request(s, &rec, &stop, &ans);
	assert_false(recorder_active(&rec));
	FILE *f = fopen(m, "rb");
	assert_non_null(f);
	unsigned char tail[8];
	fseek(f, -8, SEEK_END);
	assert_int_equal(fread(tail, 1, 8, f), 8);
	fclose(f);
	assert_memory_equal(tail, "\x89MCAP0\r\n", 8);

	/* a CSV recorder ignores recorder_put */
	start = start_of("run.csv", 3);
	publisher_recording_request(s, &rec, &start, &ans);
	assert_false(recorder_is_mcap(&rec));
	recorder_put(&rec, PAMHIL_MCAP_PLANT_STATE, &ps, 0, 0);
	assert_int_equal(rec.rows, 0);
	publisher_recording_request(s, &rec, &stop, &ans);
	assert_int_equal(file_size(c), header_size());
	unlink(m);
	unlink(c);
	close(s->record_dirfd);
	rmdir(dir);
	free(s);
}

/* the Reference of a sample: the seq and plant time of the state it goes with */
static void test_reference(void **state)
{
	(void)state;
	struct hil_sample x = {.period = 77, .t_s = 0.077, .has_reference = true,
			       .reference_position_m = 0.8, .reference_has_velocity = true,
			       .reference_velocity_m_s = -0.25};
	pamhil_Reference m;
	memset(&m, 0x5a, sizeof m);
	publisher_fill_reference(&m, &x, 9);
	assert_int_equal(m.rig_id, 9);
	assert_int_equal(m.seq, 77);
	assert_true(m.t_from_s == 0.077);
	assert_true(m.position_m == 0.8);
	assert_true(m.has_velocity && m.velocity_m_s == -0.25);
	x.reference_has_velocity = false;
	publisher_fill_reference(&m, &x, 9);
	assert_false(m.has_velocity);
	assert_true(m.velocity_m_s == 0.0);
}

/* the answers kept for a ServerCommand's resend: the newest of a seq,
 * up to PUBLISHER_ANSWERS_KEPT back */
static void test_command_answers(void **state)
{
	(void)state;
	struct command_answers a = {0};
	assert_null(command_answers_find(&a, 1));
	struct command_answer x = {.seq = 1, .status = 0};
	command_answers_add(&a, &x);
	x = (struct command_answer){.seq = 2, .status = -13, .reason = "refused"};
	command_answers_add(&a, &x);
	assert_int_equal(command_answers_find(&a, 1)->status, 0);
	assert_string_equal(command_answers_find(&a, 2)->reason, "refused");
	for (uint64_t q = 3; q < 3 + PUBLISHER_ANSWERS_KEPT - 1; q++) {
		x = (struct command_answer){.seq = q};
		command_answers_add(&a, &x);
	}
	assert_null(command_answers_find(&a, 1)); /* the oldest gone */
	assert_non_null(command_answers_find(&a, 2));
	assert_null(command_answers_find(&a, 999));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_status),
		cmocka_unit_test(test_state),
		cmocka_unit_test(test_event),
		cmocka_unit_test(test_step_reply),
		cmocka_unit_test(test_reference),
		cmocka_unit_test(test_recording_requests),
		cmocka_unit_test(test_command_answers),
		cmocka_unit_test(test_recording_mcap),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
