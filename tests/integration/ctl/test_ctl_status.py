"""test_ctl_status.py - pamctl's observers and one-shot commands against a
pamhild in sim mode: status --json and safety status --json carry their
keys; commands are acknowledged and applied; watch is decimated to ~10
lines/s (every state with --all); record writes every PlantState to CSV and
reports the periods it covered; the server's own recording starts in its
record_dir, a second start is refused with the server's reason, it stops;
step is refused outside lockstep."""
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import time

from ctl_harness import Server, check, fail, parse_args

args = parse_args()
# the keys: ServerStatus's fields in idl/pamhil.idl (read by the contract's
# generator), the timing objects named with their unit, and rejected's total
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "idl"))
sys.dont_write_bytecode = True
import gen_types  # noqa: E402

_idl = gen_types.parse(os.path.join(os.path.dirname(gen_types.__file__), "pamhil.idl"))
_members = dict((t[0], t[1]) for t in _idl.structs)["ServerStatus"]
STATUS_KEYS = {m["name"] + ("_us" if m["kind"] == "STRUCT" else "") for m in _members} | {"rejected_total"}
TIMING_KEYS = {"min", "mean", "p50", "p99", "max"}
REJECT_NAMES = {wire for _, wire, _, _ in gen_types.enums(_idl)["REJECT"]}

RECDIR = tempfile.mkdtemp(prefix="pamhil-ctl-recdir-")  # the server's [log] record_dir

with Server(args, args.pamhild, args.pamctl, mode="sim", extra=["--set", f"log.record_dir={RECDIR}"]) as srv:
    st, _ = srv.ctl_json("status", "--json")
    check(set(st) == STATUS_KEYS, f"status --json has exactly the keys {sorted(STATUS_KEYS)}")
    for k in ("wake_latency_us", "compute_us"):
        check(set(st[k]) == TIMING_KEYS, f"status {k} has min, mean, p50, p99, max")
        t = st[k]
        check(0 <= t["min"] <= t["p50"] <= t["p99"] <= t["max"] and t["min"] <= t["mean"] <= t["max"],
              f"status {k}: min <= p50 <= p99 <= max and min <= mean <= max ({t})")
    check(set(st["rejected"]) == REJECT_NAMES, "status rejected: one count per cause, by name")
    check(st["mode"] == "sim" and st["rate_hz"] == 1000 and st["rig_id"] == args.rig,
          f"status: mode sim, 1000 Hz, rig {args.rig} ({st['mode']}, {st['rate_hz']}, {st['rig_id']})")
    print(f"measured: wake latency p50 {st['wake_latency_us']['p50']:.1f} us, "
          f"p99 {st['wake_latency_us']['p99']:.1f} us; compute p99 {st['compute_us']['p99']:.1f} us")

    sf, _ = srv.ctl_json("safety", "status", "--json")
    check({"state", "cause"} <= set(sf) and sf["state"] in ("normal", "tripped"),
          f"safety status --json: state and cause by name ({sf['state']}, {sf['cause']})")

    # a live controller for half a second: applied, and the plant moves
    before = st["commands_applied"]
    p = srv.ctl("valve", "fill", "--repeat", "200", "--for", "500ms")
    check(p.returncode == 0 and "acknowledged" in p.stdout, f"valve fill --repeat: {p.stdout.strip()}")
    st2, _ = srv.ctl_json("status", "--json")
    # (the status is up to 100 ms old, and a loaded machine streams slower)
    check(st2["commands_applied"] >= before + 10,
          f"commands applied {before} -> {st2['commands_applied']} (>= 10 more)")
    for words in (["operator", "10"], ["disturb", "sensor-bias", "pressure", "0.01"],
                  ["disturb", "leak", "1e-7"], ["disturb", "load", "25", "--at", "1000"],
                  ["disturb", "clear"], ["reset-plant"]):
        p = srv.ctl(*words)
        check(p.returncode == 0 and "acknowledged" in p.stdout, f"pamctl {' '.join(words)}: acknowledged")

    # watch: ~10 lines/s by default, every state with --all (bounds loose)
    p = srv.ctl("watch", "--for", "2s")
    n = len([l for l in p.stdout.splitlines() if l and not l.startswith("#")])
    check(p.returncode == 0 and 8 <= n <= 30, f"watch --for 2s: {n} lines (about 20)")
    p = srv.ctl("watch", "--all", "--for", "1s")
    n = len([l for l in p.stdout.splitlines() if l and not l.startswith("#")])
    check(p.returncode == 0 and n >= 500, f"watch --all --for 1s: {n} lines (about 1000)")

    # record: a CSV in the columns of the server's recording, periods increasing, the report line
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "states.csv")
        p = srv.ctl("record", path, "--for", "2s")
        check(p.returncode == 0 and "covered" in p.stdout, f"record: {p.stdout.strip()}")
        with open(path) as f:
            rows = list(csv.DictReader(f))
        seqs = [int(r["period"]) for r in rows]
        check(len(rows) >= 1000 and all(b > a for a, b in zip(seqs, seqs[1:])),
              f"record --for 2s: {len(rows)} rows, seq increasing")
        covered = seqs[-1] - seqs[0] + 1
        words = p.stdout.split()
        reported = int(words[words.index("covered,") - 1])
        missing = int(words[words.index("missing") - 1])
        check(reported == covered and missing == covered - len(rows),
              f"record reports {reported} covered / {missing} missing = rows' seq span {covered}")
        print(f"measured: record 2 s at 1 kHz: {len(rows)} states, {missing} missing")

        server_csv = os.path.join(RECDIR, "server.csv")
        p = srv.ctl("record-server", "start", "server.csv")
        check(p.returncode == 0 and "records into" in p.stdout, f"record-server start: {p.stdout.strip()}")
        st3, _ = srv.ctl_json("status", "--json")
        check(st3["command_status"] == 0 and st3["command_reason"] == "" and st3["command_seq"] > 0,
              f"status: the command answered as done ({st3['command_seq']}, {st3['command_status']})")
        p = srv.ctl("record-server", "start", "other.csv")
        check(p.returncode == 1 and "a recording is running: server.csv" in p.stderr,
              f"record-server start while recording: refused, exit 1 ({p.stderr.strip()})")
        p = srv.ctl("watch", "--for", "500ms")
        p = srv.ctl("record-server", "stop")
        check(p.returncode == 0 and "stopped" in p.stdout, f"record-server stop: {p.stdout.strip()}")
        with open(server_csv) as f:
            n = sum(1 for _ in f)
        check(n >= 300, f"the server's recording has {n} lines")
        with open(server_csv) as f, open(path) as g:
            server_header, client_header = f.readline().strip(), g.readline().strip()
        check(client_header == server_header,
              "pamctl record writes the columns of the server's recording (idl/pamhil_recording.h)")
        server_only = ("true_x_m", "true_pressure_MPa_gauge", "contact")
        check(all(r[c] == "" for r in rows for c in server_only),
              f"pamctl record leaves the server's own columns {server_only} empty")

    p = srv.ctl("step")
    check(p.returncode == 1 and "lockstep" in p.stderr, "step in sim mode: refused, exit 1")
    # one command arms the watchdog; with nothing after it, it trips
    p = srv.ctl("valve", "hold")
    check(p.returncode == 0, "valve hold (one shot): acknowledged")
    srv.ctl("watch", "--for", "1s")  # > the 0.5 s test watchdog
    sf, _ = srv.ctl_json("safety", "status", "--json")
    check(sf["state"] == "tripped" and sf["cause"] == "watchdog" and sf["last_event"] is not None
          and sf["last_event"]["cause"] == "watchdog",
          f"no live controller: safety tripped by the watchdog ({sf['state']}, {sf['cause']})")
    p = srv.ctl("safety", "reset")
    check(p.returncode == 1 and "refused" in p.stderr,
          f"safety reset with no commands: refused, exit 1 ({p.stderr.strip()})")
    stream = subprocess.Popen([args.pamctl, "--domain", str(args.domain), "--rig-id", str(args.rig),
                               "valve", "hold", "--repeat", "200", "--for", "3s"],
                              stdout=subprocess.DEVNULL)
    time.sleep(0.7)
    p = srv.ctl("safety", "reset")
    stream.wait(30)
    check(p.returncode == 0 and "normal" in p.stdout,
          f"safety reset while a controller streams: {p.stdout.strip() or p.stderr.strip()}")
shutil.rmtree(RECDIR, ignore_errors=True)
