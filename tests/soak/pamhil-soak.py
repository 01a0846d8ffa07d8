#!/usr/bin/env python3
"""pamhil-soak - run pamhild and a controller side by side for a long time, on
two cores, inject faults on a schedule, and report what a user must be able to
trust at the end: timing, commands, states, safety trips, memory.

  pamhil-soak [--duration S] [--stress N] [--json FILE] [--plot DIR] [--rate HZ]
              [--faults separation,bias,pause|none] [--fault-every S]
              [--cyclictest alongside|before|none] [--report-every S] ...
  pamhil-soak --help     every option; docs/realtime.md explains every figure

pamhild runs its RT thread on --rt-cpu (SCHED_FIFO --priority) and its DDS
threads on --ctl-cpu; the controller (pamhil-soak-controller) is pinned to
--ctl-cpu too. The server records every period into a FIFO that this script
reads as it goes (so a 4 h soak needs no disk); the controller logs every
command it writes (seq, send time). From those two streams:

  applied      a command whose seq appears in the recording's last_valve_seq
  superseded   not applied, but a newer command was applied within W of its
               sending (ValveCommand is KEEP_LAST 1: the newest wins)
  blocked      not applied, nothing newer applied within W, and the safety
               layer was tripped in that window (commands blocked)
  unobserved   not applied and no recorded server period covers [sent, sent+W]
               (server down or starting, or its recording lost to a SIGKILL)
  late         not applied, not tripped, and the first newer command reached
               the plant only after W: the command path stalled for > W
  lost         every other command: a server ran and took commands, yet
               neither this command nor any newer one reached the plant in
               W + 2 s (e.g. a controller's last command that never arrived)
  reordered    periods in which the applied seq is smaller than a seq applied
               before (over the whole soak, across restarts: seqs start at
               each controller's CLOCK_MONOTONIC ns, so they keep increasing)
  applied_twice  the subset of reordered where that seq had been applied before
W is the watchdog timeout (--watchdog, the server's safety.watchdog_timeout_s).

Trips come from the recording (safety_state 0 -> 1) and are expected when a
window opened for their cause contains them: the controller's own (before a
separation or a pause), a controller kill, a loss segment marked '!'.
Exit: 0 done (the figures may still be bad: read them), 1 failure to run,
2 bad usage, 77 cannot run here (--netns without root or ip netns).
"""
import os
import sys

# filled in by meson (configure_file); unused when the file is run unconfigured
LOOPBACK_XML_SOURCE = "@LOOPBACK_XML_SOURCE@"
PAMHIL_DATADIR = "@PAMHIL_DATADIR@"
BUILD_ROOT = "@BUILD_ROOT@"

HERE = os.path.dirname(os.path.abspath(__file__))


def soaklib_dir():
    """where the soaklib package is: beside this file (source and build tree),
    else installed under the data directory (relative to bindir first)"""
    cands = [HERE, os.path.join(HERE, "..", "share", "pamhil", "python")]
    if not PAMHIL_DATADIR.startswith("@"):
        cands.append(os.path.join(PAMHIL_DATADIR, "python"))
    for c in cands:
        if os.path.isfile(os.path.join(c, "soaklib", "__init__.py")):
            return c
    return HERE


sys.path.insert(0, soaklib_dir())
from soaklib.main import main  # noqa: E402 (the path first)
from soaklib.places import Places  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:], __doc__, Places(HERE, BUILD_ROOT, PAMHIL_DATADIR, LOOPBACK_XML_SOURCE)))
