"""common.py - what every part of pamhil-soak shares: exit codes, the server's
names of trip causes and reject causes (indices as in the recording and in
ServerStatus), the clock and the log."""
import time

EXIT_OK, EXIT_FAIL, EXIT_USAGE, EXIT_SKIP = 0, 1, 2, 77
CAUSES = ["none", "overspeed", "load_separation", "watchdog", "pressure_limit", "stroke_limit",
          "position_limit", "can_heartbeat", "can_bus_off", "can_error_passive", "can_stale_pdo", "residual"]
REJECTS = ["not_finite", "mode_range", "u_range", "force_range", "unknown_rig", "stale", "out_of_order",
           "blocked", "fault_range", "mailbox_full", "lockstep", "can_frame", "server_command"]


def mono_ns():
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)


def log(msg):
    print(msg, flush=True)
