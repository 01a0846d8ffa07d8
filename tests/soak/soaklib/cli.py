"""cli.py - pamhil-soak's command line."""
import argparse
import re

from .faults import parse_loss
from .places import find_program


def duration(text):
    """seconds from '60', '60s', '500ms', '10min', '4h' (argparse type)"""
    m = re.fullmatch(r"\s*([\d.]+(?:e[+-]?\d+)?)\s*(ms|s|min|m|h|)\s*", text)
    if not m:
        raise argparse.ArgumentTypeError(f"'{text}': expected a duration like 60, 90s, 10min, 4h")
    return float(m.group(1)) * {"ms": 1e-3, "s": 1.0, "": 1.0, "min": 60.0, "m": 60.0, "h": 3600.0}[m.group(2)]


def parse_args(argv, doc, places):
    """doc: pamhil-soak's docstring (its first paragraph is the description)"""
    ap = argparse.ArgumentParser(prog="pamhil-soak", description=doc.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="Every figure is explained in docs/realtime.md.")
    ap.add_argument("--duration", type=duration, default=60.0, help="length of the soak: 60, 90s, 10min, 4h (default 60 s)")
    ap.add_argument("--rate", type=float, default=1000.0, help="pamhild rate_hz (default 1000)")
    ap.add_argument("--stress", type=int, default=0, help="stress-ng --cpu N beside the soak (default 0: none)")
    ap.add_argument("--json", help="write the JSON summary here")
    ap.add_argument("--plot", help="write gnuplot PNGs (latency histograms, RSS, apply latency) into this directory")
    ap.add_argument("--faults", default="separation,bias,pause",
                    help="fault slots between cycles: separation,bias,pause or none")
    ap.add_argument("--fault-every", type=duration, default=60.0, help="seconds between fault slots (default 60)")
    ap.add_argument("--pause", type=float, default=0.3, help="controller pause of the pause fault [s] (> --watchdog)")
    ap.add_argument("--setpoint-hold", type=float, default=2.0, help="seconds per random set point")
    ap.add_argument("--no-lift-lower", action="store_true", help="set points only, no FILL/EXHAUST in the cycle")
    ap.add_argument("--seed", type=int, default=1, help="set-point seed (each controller incarnation adds 1)")
    ap.add_argument("--watchdog", type=float, default=0.1,
                    help="safety.watchdog_timeout_s of pamhild and the window W of the command classes (0.1)")
    ap.add_argument("--max-age-ms", type=float, default=0.0,
                    help="pamhild server.command_max_age_ms (0: off, the server's default)")
    ap.add_argument("--stale-every", type=int, default=0,
                    help="make every Nth command deliberately stale (1 s old): it must be rejected")
    ap.add_argument("--cyclictest", choices=["alongside", "before", "none"], default="alongside",
                    help="baseline: cyclictest on the RT core one priority below pamhild for the whole soak "
                         "after warm-up (default), or before the soak for --cyclictest-s at pamhild's priority")
    ap.add_argument("--cyclictest-s", type=float, default=20.0, help="seconds of cyclictest in 'before' mode")
    ap.add_argument("--report-every", type=duration, default=60.0, help="seconds between progress reports")
    ap.add_argument("--warmup", type=float, default=None,
                    help="seconds before RSS start and the post-warm-up figures (default min(10, duration/6))")
    ap.add_argument("--rt-cpu", type=int, default=1, help="pamhild's RT core (default 1)")
    ap.add_argument("--ctl-cpu", type=int, default=0, help="controller and pamhild's DDS threads (default 0)")
    ap.add_argument("--priority", type=int, default=80, help="pamhild's SCHED_FIFO priority (80)")
    ap.add_argument("--ctl-priority", type=int, default=0, help="controller SCHED_FIFO priority (0: normal)")
    ap.add_argument("--domain", type=int, default=60, help="DDS domain (default 60)")
    ap.add_argument("--rig-id", type=int, default=1)
    ap.add_argument("--kill-controller-every", type=duration, default=0.0,
                    help="SIGKILL the controller every S seconds and start a new one")
    ap.add_argument("--restart-server-every", type=duration, default=0.0,
                    help="stop pamhild every S seconds and start a new one")
    ap.add_argument("--restart-server-signal", choices=["term", "kill", "alternate"], default="term",
                    help="how pamhild is stopped for a restart (alternate: SIGTERM, SIGKILL, ...)")
    ap.add_argument("--restart-delay", type=float, default=0.5, help="seconds between a stop and the new start")
    ap.add_argument("--netns", action="store_true",
                    help="server and controller in two network namespaces joined by a veth pair (root)")
    ap.add_argument("--loss", help="with --netns: 'T:PCT[!],...' packet loss from T s on ('!': trip expected)")
    ap.add_argument("--set", dest="server_set", action="append", default=[],
                    help="extra pamhild --set SECTION.KEY=VALUE (repeatable)")
    ap.add_argument("--keep", help="work directory to keep (logs, send log, controller events)")
    ap.add_argument("--keep-recording", action="store_true",
                    help="with --keep: also a copy of every server recording (recording-N.csv; 250 B a period)")
    ap.add_argument("--pamhild", help="pamhild binary")
    ap.add_argument("--controller", help="pamhil-soak-controller binary")
    ap.add_argument("--pamctl", help="pamctl binary (final ServerStatus)")
    a = ap.parse_args(argv)
    if a.duration <= 0 or a.rate <= 0 or a.watchdog <= 0:
        ap.error("--duration, --rate and --watchdog must be > 0")
    if "pause" in a.faults and a.pause <= a.watchdog:
        ap.error(f"--pause {a.pause:g} must be longer than --watchdog {a.watchdog:g}")
    if a.loss and not a.netns:
        ap.error("--loss needs --netns (loss is made by nftables inside the controller's namespace)")
    if a.loss:
        try:
            parse_loss(a.loss)
        except ValueError as e:
            ap.error(str(e))
    if a.warmup is None:
        a.warmup = min(10.0, a.duration / 6.0)
    a.pamhild = find_program(places, "pamhild", a.pamhild)
    a.controller = find_program(places, "pamhil-soak-controller", a.controller)
    a.pamctl = find_program(places, "pamctl", a.pamctl)
    if not a.pamhild or not a.controller:
        ap.error("cannot find pamhild / pamhil-soak-controller: give --pamhild / --controller")
    return a
