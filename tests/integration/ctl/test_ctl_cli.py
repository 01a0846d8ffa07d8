"""test_ctl_cli.py - pamctl and the example controllers without a server:
every bad argument exits 2 with one line naming it and its bound; with no
server on the domain they exit 1 with one line, within their --timeout."""
from ctl_harness import parse_args, run, check

args = parse_args()
D = str(args.domain)  # nobody serves our rig there
R = str(args.rig)

bad = [
    (["valve", "prop", "1.5"], ["valve prop U", "[-1, 1]"]),
    (["valve", "prop", "nan"], ["valve prop U"]),
    (["valve", "prop"], ["missing U"]),
    (["valve", "open"], ["mode 'open'"]),
    (["valve", "fill", "0.3"], ["takes no U"]),
    (["valve", "hold", "--repeat", "0"], ["--repeat", "[1, 10000]"]),
    (["valve", "hold", "--for", "3h"], ["--for", "not a duration"]),
    (["operator", "500"], ["operator Q", "[-200, 200]"]),
    (["operator", "abc"], ["operator Q", "not a number"]),
    (["operator"], ["operator Q", "missing"]),
    (["disturb", "load", "-3"], ["disturb load KG", "[0, 1000]"]),
    (["disturb", "sensor-bias", "force", "1"], ["sensor 'force'"]),
    (["disturb", "sensor-bias", "pressure", "2"], ["MPa", "[-1, 1]"]),
    (["disturb", "leak", "1"], ["AREA_M2", "0.001"]),
    (["disturb", "separate", "--at", "-1"], ["--at"]),
    (["disturb", "separate", "now"], ["unexpected argument 'now'"]),
    (["disturb", "explode"], ["kind 'explode'"]),
    (["disturb"], ["missing kind"]),
    (["record", "x.csv"], ["--for"]),
    (["record", "x.csv", "--for", "10h"], ["not a duration"]),
    (["record", "/nonexistent-dir/x.csv", "--for", "1s"], ["cannot write"]),
    (["scenario", "dance"], ["'dance'", "lift-lower or separation"]),
    (["scenario", "lift-lower", "--jsn"], ["--jsn"]),
    (["safety", "restart"], ["action 'restart'"]),
    (["safety", "reset", "--json"], ["--json"]),
    (["record-server", "start"], ["missing NAME"]),
    (["record-server", "pause"], ["'pause'"]),
    (["step", "0"], ["step N", "[1, 100000]"]),
    (["step", "1.5"], ["step N"]),
    (["status", "extra"], ["unexpected argument 'extra'"]),
    (["watch", "--for", "0s"], ["watch --for"]),
    (["--domain", "300", "status"], ["--domain", "232"]),
    (["--rig-id", "-1", "status"], ["--rig-id"]),
    (["--timeout", "0", "status"], ["--timeout"]),
    (["--verbose", "status"], ["unknown option --verbose"]),
    (["fly"], ["unknown verb 'fly'"]),
]
for words, needles in bad:
    p = run([args.pamctl, "--domain", D, "--rig-id", R, "--timeout", "0.5"] + words, 30)
    lines = p.stderr.strip().splitlines()
    check(p.returncode == 2 and len(lines) == 1 and all(n in lines[0] for n in needles),
          f"pamctl {' '.join(words)} -> exit 2, one line naming {needles} "
          f"(got {p.returncode}: {p.stderr.strip()!r})")

p = run([args.pamctl], 30)
check(p.returncode == 2 and "usage" in p.stderr, "pamctl without a verb -> usage, exit 2")
p = run([args.pamctl, "--help"], 30)
check(p.returncode == 0 and "scenario lift-lower" in p.stdout, "pamctl --help -> exit 0")

for prog, words, needle in [
        (args.pid, [], "missing SETPOINT_M"),
        (args.pid, ["3"], "SETPOINT_M"),
        (args.pid, ["0.6", "--kp", "-1"], "--kp"),
        (args.pid, ["0.6", "--rate", "50"], "--rate HZ"),
        (args.pid, ["0.6", "--gain", "1"], "unknown option --gain"),
        (args.bangbang, ["0.6", "--band", "0"], "--band M"),
        (args.bangbang, ["0.6", "--duration", "-1"], "--duration S"),
        (args.bangbang, ["0.6", "0.7"], "unexpected argument '0.7'")]:
    p = run([prog] + words, 30)
    check(p.returncode == 2 and needle in p.stderr,
          f"{prog.split('/')[-1]} {' '.join(words)} -> exit 2 naming {needle!r} "
          f"(got {p.returncode}: {p.stderr.strip()!r})")

# no server: exit 1, one line, within the timeout (plus start-up)
for words in (["status"], ["status", "--json"], ["valve", "fill"], ["safety", "status"],
              ["scenario", "lift-lower", "--json"], ["record", "/dev/null", "--for", "1s"],
              ["watch", "--for", "2s"], ["step"]):
    p = run([args.pamctl, "--domain", D, "--rig-id", R, "--timeout", "0.5"] + words, 30)
    lines = p.stderr.strip().splitlines()
    check(p.returncode == 1 and len(lines) == 1 and "no pamhild" in lines[0] and p.elapsed < 10,
          f"no server: pamctl {' '.join(words)} -> exit 1 with one line in "
          f"{p.elapsed:.2f} s (got {p.returncode}: {p.stderr.strip()!r})")
for prog in (args.pid, args.bangbang):
    p = run([prog, "0.6", "--domain", D, "--rig-id", R, "--timeout", "0.5"], 30)
    check(p.returncode == 1 and "no pamhild" in p.stderr and p.elapsed < 10,
          f"no server: {prog.split('/')[-1]} -> exit 1 (got {p.returncode}: {p.stderr.strip()!r})")
