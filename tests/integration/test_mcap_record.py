#!/usr/bin/env python3
"""MCAP recordings and the black box (issue 12), read by @mcap/core, an MCAP
reader no one here wrote (tests/js/mcap_check.mjs, installed by
scripts/install-deps.sh from tests/js/package-lock.json).

1. pamhild --record X.mcap at 1 kHz while a controller, an operator and a
   fault injector talk to it and `pamctl record Y.mcap` listens: the indexed
   reader opens both (footer, summary CRC, chunk and message indexes, chunk
   CRCs, the data section's CRC); one jsonschema schema per channel whose
   properties are the IDL's members in order; every message has exactly
   those keys; PlantState count = the periods the server ran (its last
   ServerStatus), seqs 1..n without a gap, plant time never going back;
   applied ValveCommands = commands_applied; OperatorInputs and
   Disturbances = those sent; SafetyEvents = the trips; ServerStatus count
   = its last seq; the statistics' counts agree with what was read; the
   streaming reader reads the same file to its footer.
2. SIGKILL during an MCAP recording: the streaming reader reads every
   complete chunk of the cut file (counted by walking its records), the
   PlantStates from period 1 without a gap; the indexed reader refuses it
   (no footer); the same file cut in the middle of its last chunk (a kill
   during a write) reads to the chunk before.
3. Lockstep: `pamctl scenario lift-lower` recorded as MCAP gives the
   golden reference's periods and values (tests/integration/ctl/golden, the
   CSV reference of test_golden_lockstep.py) in every sampled row, bit for
   bit, printed back with %.17g.
4. The black box: [log] blackbox_s = 2, blackbox_after_s = 1; a separation
   at 3 s (`pamctl scenario separation`): blackbox-<UTC>-load_separation.mcap
   appears in record_dir, holds the trip's SafetyEvent and every period
   from 2 s before the trip to 1 s after it.
5. RECORD_START with a .mcap name (`pamctl record-server start NAME`, a
   file of [log] record_dir) and RECORD_STOP: a valid file of mode 0640 in
   record_dir, its ServerStatus says recording and answers the command.
6. Refusals: an MCAP path that cannot be written, a record_dir that does
   not exist, blackbox_s out of bounds: one line each, exit 1 / 1 / 2."""
import glob
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import PAMCTL, PAMHILD, SOURCE, Server, check, finish, run  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 180
JS = os.path.join(SOURCE, "tests", "js")
NODE = shutil.which("node")
if NODE is None or not os.path.isdir(os.path.join(JS, "node_modules", "@mcap", "core")):
    print("SKIP: node or tests/js/node_modules missing (scripts/install-deps.sh runs npm ci)")
    sys.exit(77)
tmp = tempfile.mkdtemp(prefix="pamhil-mcap-")
TOPICS = {"pamhil_PlantState": "PlantState", "pamhil_ValveCommand": "ValveCommand",
          "pamhil_OperatorInput": "OperatorInput", "pamhil_Disturbance": "Disturbance",
          "pamhil_SafetyEvent": "SafetyEvent", "pamhil_ServerStatus": "ServerStatus"}


def mcap_check(mode, path, dump=None):
    cmd = [NODE, os.path.join(JS, "mcap_check.mjs"), mode, path] + (["--dump", dump] if dump else [])
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if r.stderr:
        sys.stdout.write(r.stderr)
    try:
        return json.loads(r.stdout)
    except json.JSONDecodeError:
        return {"fatal": f"no JSON from mcap_check (exit {r.returncode}): {r.stdout[:300]}"}


def pamctl(*args, timeout=60):
    return run([PAMCTL, "--domain", str(domain), "--timeout", "20"] + [str(a) for a in args], timeout)


def idl_members():
    """struct name -> its member names in order, from idl/pamhil.idl"""
    text = open(os.path.join(SOURCE, "idl", "pamhil.idl")).read()
    text = re.sub(r"//[^\n]*", "", text)
    out = {}
    for m in re.finditer(r"struct\s+(\w+)\s*\{(.*?)\};", text, re.S):
        out[m.group(1)] = [re.sub(r"\[.*\]", "", d.split()[-1]) for d in
                           (x.strip() for x in m.group(2).split(";")) if d]
    return out


def jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def check_schemas(tag, d):
    idl = idl_members()
    by_id = {s["id"]: s for s in d["schemas"]}
    check(len(d["channels"]) == 6 and {c["topic"] for c in d["channels"]} == set(TOPICS),
          f"{tag}: one channel per recorded topic, named as the DDS topic")
    for c in d["channels"]:
        s = by_id.get(c["schema_id"], {})
        t = TOPICS.get(c["topic"], "?")
        props = list(s.get("schema", {}).get("properties", {}))
        ok = (c["message_encoding"] == "json" and s.get("encoding") == "jsonschema" and
              s.get("name") == f"pamhil::{t}" and props == idl.get(t))
        if t == "ServerStatus":
            nested = list(s["schema"]["properties"]["wake_latency"]["properties"])
            ok = ok and nested == idl["TimingStats"]
        check(ok, f"{tag}: {c['topic']}: json messages, jsonschema pamhil::{t}, properties = the IDL's "
                  f"{len(props)} members in order")


def check_reader_basics(tag, d):
    if not check("fatal" not in d, f"{tag}: @mcap/core McapIndexedReader opens it ({d.get('fatal')})"):
        return False
    st = d["statistics"]
    counts = {t: v["messages"] for t, v in d["topics"].items()}
    check(d.get("data_section_crc_ok") is True, f"{tag}: the DataEnd's data-section CRC is right "
                                               f"(the summary CRC and every chunk CRC were checked by the reader)")
    check(st["message_count"] == sum(counts.values()) and
          all(st["channel_message_counts"][t] == counts.get(t, 0) for t in TOPICS),
          f"{tag}: statistics agree with the {st['message_count']} messages read through the index")
    check(st["chunk_count"] == d["chunk_indexes"] and st["chunk_count"] >= 2,
          f"{tag}: {st['chunk_count']} chunks, one chunk index each")
    bad = {t: v["key_mismatches"] for t, v in d["topics"].items() if v["key_mismatches"]}
    check(not bad, f"{tag}: every message has exactly its schema's keys, in order ({bad or 'all'})")
    back = {t: v["log_backwards"] for t, v in d["topics"].items() if v["log_backwards"]}
    check(not back, f"{tag}: log times never go back within a channel ({back or 'none'})")
    seqm = {t: v["sequence_mismatches"] for t, v in d["topics"].items() if v["sequence_mismatches"]}
    check(not seqm, f"{tag}: each message's sequence is its seq ({seqm or 'all'})")
    return True


def check_plant(tag, ps, periods):
    check(ps["first_seq"] == 1 and ps["last_seq"] == periods and ps["messages"] == periods and
          ps["seq_gaps"] == 0,
          f"{tag}: PlantState {ps['messages']} messages, seq {ps['first_seq']}..{ps['last_seq']} without a "
          f"gap = the {periods} periods the server ran")
    check(ps["t_sim_backwards"] == 0, f"{tag}: plant time never goes back")
    check(ps["publish_is_t_mono"] == ps["messages"], f"{tag}: PlantState log time = its t_mono_ns")


# ---- 1. a recording of everything, and pamctl's -----------------------------------------
rec = os.path.join(tmp, "run.mcap")
ctl_rec = os.path.join(tmp, "pamctl.mcap")
srv = Server(["--rate", "1000", "--record", rec, "--set", "safety.watchdog_timeout_s=0.2"], domain)
if check(srv.wait_ready(), "1: pamhild started with --record run.mcap"):
    listener = subprocess.Popen([PAMCTL, "--domain", str(domain), "--timeout", "20", "record", ctl_rec,
                                 "--for", "6s"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(1.5)  # pamctl's readers matched (it waits for the server first)
    # each exits 0 (run() checks); pamctl operator once a PlantState shows its input applied
    for f in (5, -3, 12, 0, 7):
        pamctl("operator", f)
    pamctl("disturb", "load", "20")
    pamctl("disturb", "sensor-bias", "pressure", "0.001")
    sent = pamctl("valve", "prop", "0.2", "--repeat", "200", "--for", "1s")
    m = re.search(r"(\d+) commands acknowledged", sent.stdout)
    n_sent = int(m.group(1)) if m else -1
    out, _ = listener.communicate(timeout=60)
    print(out.strip())
    time.sleep(0.5)  # the watchdog trips once the commands stop
    rc = srv.stop()
    check(rc == 0, f"1: pamhild exit status {rc}")
    d = mcap_check("indexed", rec)
    if check_reader_basics("1: run.mcap", d):
        check_schemas("1: run.mcap", d)
        last = d["last_status"] or {}
        t = d["topics"]
        cnt = {k: t.get(k, {}).get("messages", 0) for k in TOPICS}
        check(last.get("states_dropped") == 0, f"1: no state dropped ({last.get('states_dropped')})")
        check_plant("1: run.mcap", t["pamhil_PlantState"], last.get("periods"))
        check(cnt["pamhil_ValveCommand"] == last.get("commands_applied") and cnt["pamhil_ValveCommand"] > 0,
              f"1: ValveCommand {cnt['pamhil_ValveCommand']} messages = commands_applied "
              f"{last.get('commands_applied')} ({n_sent} sent)")
        check(cnt["pamhil_OperatorInput"] == 5, f"1: OperatorInput {cnt['pamhil_OperatorInput']} messages = 5 sent")
        check(cnt["pamhil_Disturbance"] == 2, f"1: Disturbance {cnt['pamhil_Disturbance']} messages = 2 sent")
        trips = last.get("safety_trips")
        check(cnt["pamhil_SafetyEvent"] == trips and trips >= 1 and
              all(e["to_state"] == 1 for e in d["events"]),
              f"1: SafetyEvent {cnt['pamhil_SafetyEvent']} messages = the {trips} trips")
        check(cnt["pamhil_ServerStatus"] == last.get("seq"),
              f"1: ServerStatus {cnt['pamhil_ServerStatus']} messages = its last seq {last.get('seq')}")
        meta = {m["name"]: m["metadata"] for m in d["metadata"]}.get("pamhil", {})
        check(meta.get("rate_hz") == "1000" and meta.get("mode") == "sim" and meta.get("rig_id") == "1",
              f"1: the Metadata record names rate, mode and rig ({meta.get('rate_hz')}, {meta.get('mode')})")
        s = mcap_check("stream", rec)
        sc = {k: s.get("topics", {}).get(k, {}).get("messages", 0) for k in TOPICS}
        check(s.get("done") is True and s.get("error") is None and sc == cnt,
              f"1: McapStreamReader reads it to the footer, the same counts ({s.get('error')})")
    d = mcap_check("indexed", ctl_rec)
    if check_reader_basics("1: pamctl.mcap", d):
        check_schemas("1: pamctl.mcap", d)
        ps = d["topics"]["pamhil_PlantState"]
        m = re.search(r"recorded (\d+) PlantStates", out)
        check(m is not None and ps["messages"] == int(m.group(1)) and ps["t_sim_backwards"] == 0,
              f"1: pamctl.mcap: {ps['messages']} PlantStates, as pamctl reported, plant time monotonic")
        # what pamctl saw of the inputs: a one-shot writer's sample can precede the
        # recorder's discovery of it and is then not delivered to it (docs/topics.md)
        got = {TOPICS[t]: d["topics"].get(t, {}).get("messages", 0) for t in TOPICS}
        said = {t: int(n) for n, t in re.findall(r"(\d+) (\w+)(?= messages|,)", out.split(";", 1)[-1])}
        check(all(said.get(t) == got[t] for t in said) and len(said) == 5,
              f"1: pamctl.mcap: the counts pamctl reported are the file's ({said})")
        vc = got["ValveCommand"]
        # a command writer keeps its newest sample only (KEEP_LAST 1): a listener that
        # falls behind on a loaded machine misses superseded ones; the server's count
        # above is the exact one
        check(0.9 * n_sent <= vc <= n_sent and 1 <= got["OperatorInput"] <= 5,
              f"1: pamctl.mcap: {vc} ValveCommands of the {n_sent} sent on the wire (at least 90 %), "
              f"{got['OperatorInput']} of 5 OperatorInputs (one writer each)")
else:
    srv.dump()

# ---- 2. SIGKILL: readable to the last complete chunk ------------------------------------


def complete_chunks(path, last=None):
    """Chunk records complete in the file, walking record lengths from the header on,
    and the bytes after the last complete record (last: [offset, length] of the last chunk)."""
    with open(path, "rb") as f:
        b = f.read()
    at, n = 8, 0
    while at + 9 <= len(b):
        op, ln = b[at], int.from_bytes(b[at + 1:at + 9], "little")
        if at + 9 + ln > len(b):
            break
        if op == 0x06:
            n += 1
            if last is not None:
                last[:] = [at, 9 + ln]
        at += 9 + ln
    return n, len(b) - at


cut = os.path.join(tmp, "killed.mcap")
srv = Server(["--rate", "1000", "--record", cut], domain)
if check(srv.wait_ready(), "2: pamhild started with --record killed.mcap"):
    t0 = time.monotonic()
    while complete_chunks(cut)[0] < 3 and time.monotonic() - t0 < 60:
        time.sleep(0.1)
    time.sleep(0.4)  # into the next chunk
    srv.stop(signal.SIGKILL)
    last_chunk = []
    chunks, tail = complete_chunks(cut, last_chunk)
    s = mcap_check("stream", cut)
    ps = s.get("topics", {}).get("pamhil_PlantState", {})
    check(s.get("error") is None and s.get("done") is False and s.get("records", {}).get("Chunk") == chunks
          and chunks >= 3,
          f"2: McapStreamReader reads all {chunks} complete chunks of the killed file "
          f"({s.get('records', {}).get('Chunk')} read, {tail} bytes of a cut record after them, error "
          f"{s.get('error')})")
    check(ps.get("first_seq") == 1 and ps.get("seq_gaps") == 0 and ps.get("messages", 0) >= 2000,
          f"2: PlantStates 1..{ps.get('last_seq')} without a gap ({ps.get('messages')} messages)")
    d = mcap_check("indexed", cut)
    check("fatal" in d, f"2: the indexed reader refuses it: {d.get('fatal', '')[:80]}")
    # the writer flushes whole chunks, so a kill leaves whole chunks; a kill in
    # the middle of a chunk's write (or a disk full) leaves part of one
    part = os.path.join(tmp, "killed-mid-chunk.mcap")
    with open(cut, "rb") as f, open(part, "wb") as g:
        g.write(f.read()[:last_chunk[0] + last_chunk[1] // 2])
    chunks2, tail2 = complete_chunks(part)
    s = mcap_check("stream", part)
    check(s.get("error") is None and s.get("records", {}).get("Chunk") == chunks2 == chunks - 1 and tail2 > 0,
          f"2: cut in the middle of its last chunk: the reader reads the {chunks2} chunks before it "
          f"({tail2} bytes of the cut one left unread)")

# ---- 3. lockstep: the golden reference's values -----------------------------------------
GOLDEN = os.path.join(SOURCE, "tests", "integration", "ctl", "golden", "lockstep-demo.json")
golden = json.load(open(GOLDEN))["lift-lower"]
lrec = os.path.join(tmp, "lockstep.mcap")
srv = Server(["--mode", "lockstep", "--record", lrec, "--set", "safety.watchdog_timeout_s=0.5",
              "--duration", "600"], domain)
if check(srv.wait_ready(), "3: pamhild --mode lockstep started"):
    r = pamctl("scenario", "lift-lower", "--json", timeout=300)
    check(r.returncode == 0, f"3: pamctl scenario lift-lower exit {r.returncode}")
    srv.stop()
    dump = os.path.join(tmp, "lockstep-dump")
    d = mcap_check("indexed", lrec, dump)
    if check_reader_basics("3: lockstep.mcap", d):
        states = [x["data"] for x in jsonl(os.path.join(dump, "pamhil_PlantState.jsonl"))]
        applied = len(jsonl(os.path.join(dump, "pamhil_ValveCommand.jsonl")))
        check(applied == d["last_status"]["commands_applied"],
              f"3: {applied} applied ValveCommands = commands_applied")

        def cell(col, st):
            name = {"period": "seq", "t_s": "t_sim_s", "damper": "damper_engaged"}.get(col, col)
            v = st[name]
            if isinstance(v, bool):
                return "1" if v else "0"
            return str(v) if isinstance(v, int) else "%.17g" % v

        shared = [c for c in golden["header"] if c not in ("true_x_m", "true_pressure_MPa_gauge", "contact")]
        idx = [golden["header"].index(c) for c in shared]
        diffs = []
        for k, ref in enumerate(golden["samples"]):
            i = k * golden["sample_every"]
            if i >= len(states):
                diffs.append(f"row {i} missing")
                break
            got = [cell(c, states[i]) for c in shared]
            want = [ref[j] for j in idx]
            if got != want:
                diffs.append(f"row {i}: " + "; ".join(f"{c} {w} -> {g}" for c, g, w in zip(shared, got, want)
                                                      if g != w)[:300])
                break
        check(len(states) == golden["periods"] and not diffs,
              f"3: {len(states)} PlantStates (reference {golden['periods']}), every {golden['sample_every']}th "
              f"= the golden CSV reference bit for bit in {len(shared)} columns {diffs[:1]}")

# ---- 4. the black box on a separation ---------------------------------------------------
bbdir = os.path.join(tmp, "blackbox")
os.makedirs(bbdir)
srv = Server(["--rate", "1000", "--set", "log.blackbox_s=2", "--set", "log.blackbox_after_s=1",
              "--set", f"log.record_dir={bbdir}", "--set", "safety.watchdog_timeout_s=5"], domain)
if check(srv.wait_ready(), "4: pamhild started with the black box (2 s before, 1 s after)"):
    # a watchdog of 5 s: a controller stalled on a loaded machine must not trip first
    r = pamctl("scenario", "separation", "--json", timeout=300)
    check(r.returncode == 0, f"4: pamctl scenario separation exit {r.returncode}: {r.stdout.strip()[:200]}")
    t0 = time.monotonic()
    files = []
    while time.monotonic() - t0 < 60:
        files = glob.glob(os.path.join(bbdir, "blackbox-*-load_separation.mcap"))
        if files and "black box: " + files[0] in srv.text():
            break
        time.sleep(0.1)
    srv.stop()
    print("\n".join(ln for ln in srv.text().splitlines() if "black box" in ln))
    check(len(files) == 1 and re.fullmatch(r"blackbox-\d{8}T\d{6}\.\d{3}Z-load_separation\.mcap",
                                           os.path.basename(files[0] if files else "")),
          f"4: one file blackbox-<UTC>-load_separation.mcap in record_dir ({[os.path.basename(f) for f in files]})")
    if files:
        dump = os.path.join(tmp, "bb-dump")
        d = mcap_check("indexed", files[0], dump)
        if check_reader_basics("4: black box", d):
            check_schemas("4: black box", d)
            ev = [e for e in d["events"] if e["cause"] == 2 and e["to_state"] == 1]
            states = jsonl(os.path.join(dump, "pamhil_PlantState.jsonl"))
            if check(len(ev) == 1 and states, f"4: the trip's SafetyEvent (load_separation) is in it"):
                trip = int(ev[0]["log_time"])
                trip_period = ev[0]["period"]
                first, last = int(states[0]["log_time"]), int(states[-1]["log_time"])
                seqs = [x["data"]["seq"] for x in states]
                # the window is of log time: on a machine that stalls, periods end late
                # and the state nearest the window's edge can be up to a stall inside it
                logs = [int(x["log_time"]) for x in states]
                stall = max(b - a for a, b in zip(logs, logs[1:]))
                edge = max(1.5e6, 2.0 * stall)
                check(trip - 2e9 <= first <= trip - 2e9 + edge,
                      f"4: the first PlantState is {(trip - first) / 1e9:.4f} s before the trip "
                      f"(window: 2 s, edge {edge / 1e6:.1f} ms: the longest gap between periods x2)")
                check(trip + 1e9 - edge <= last <= trip + 1e9,
                      f"4: the last PlantState is {(last - trip) / 1e9:.4f} s after the trip (window: 1 s)")
                check(seqs == list(range(seqs[0], seqs[0] + len(seqs))) and seqs[0] < trip_period < seqs[-1],
                      f"4: periods {seqs[0]}..{seqs[-1]} without a gap, the trip period {trip_period} inside")
                # PlantState.seq counts the periods done after it, SafetyEvent.period is
                # the index of the period whose start tripped: the same period
                tripped = next((x["data"] for x in states if x["data"]["safety_state"] == 1), {})
                check(tripped.get("seq") == trip_period + 1 and tripped.get("safety_cause") == 2,
                      f"4: the first tripped PlantState (seq {tripped.get('seq')}) is the trip period's")
                meta = {m["name"]: m["metadata"] for m in d["metadata"]}.get("pamhil", {})
                check(meta.get("blackbox_cause") == "load_separation" and
                      meta.get("blackbox_trip_period") == str(trip_period),
                      f"4: the metadata names the cause and the trip period ({meta.get('blackbox_trip_period')})")
                n_status = d["topics"].get("pamhil_ServerStatus", {}).get("messages", 0)
                check(25 <= n_status <= 35, f"4: {n_status} ServerStatus messages in the 3 s window (10 Hz)")

# ---- 5. RECORD_START / RECORD_STOP with a .mcap name ------------------------------------
recdir = os.path.join(tmp, "recdir")
os.mkdir(recdir)
srec = os.path.join(recdir, "started.mcap")
srv = Server(["--rate", "1000", "--set", f"log.record_dir={recdir}"], domain)
if check(srv.wait_ready(), "5: pamhild started without a recording"):
    r1 = pamctl("record-server", "start", "started.mcap")
    time.sleep(1.5)
    r2 = pamctl("record-server", "stop")
    check(r1.returncode == 0 and r2.returncode == 0,
          f"5: record-server start started.mcap / stop: {r1.stdout.strip()} / {r2.stdout.strip()}")
    t0 = time.monotonic()
    while "recording stopped" not in srv.text() and time.monotonic() - t0 < 20:
        time.sleep(0.05)
    check(os.path.exists(srec) and (os.stat(srec).st_mode & 0o7777) == 0o640,
          f"5: started.mcap in record_dir, mode 0640 ({oct(os.stat(srec).st_mode & 0o7777) if os.path.exists(srec) else 'absent'})")
    d = mcap_check("indexed", srec)
    if check("fatal" not in d, f"5: started.mcap opens ({d.get('fatal')})"):
        ps = d["topics"].get("pamhil_PlantState", {})
        check(ps.get("messages", 0) > 500 and ps.get("seq_gaps") == 0,
              f"5: {ps.get('messages')} PlantStates without a gap")
        last = d.get("last_status") or {}
        check(last.get("recording") is True, "5: its ServerStatus says recording")
        check(last.get("command_status") == 0 and last.get("command_reason") == "" and
              last.get("command_seq", 0) > 0,
              f"5: its ServerStatus answers the RECORD_START: done ({last.get('command_seq')})")
    srv.stop()

# ---- 6. refusals -------------------------------------------------------------------------
for args, want, code in (
        (["--record", "/nonexistent-dir/x.mcap"], "record /nonexistent-dir/x.mcap: No such file or directory", 1),
        (["--set", "log.blackbox_s=1", "--set", "log.record_dir=/nonexistent-dir"],
         "black box: [log] record_dir = /nonexistent-dir: No such file or directory", 1),
        (["--set", "log.blackbox_s=100"], "[log] blackbox_s = 100: must be a number in [0, 60] s", 2)):
    p = subprocess.run([PAMHILD, "--domain", str(domain)] + args, capture_output=True, text=True, timeout=60)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip() and "pamhild: " in ln and want in ln]
    check(p.returncode == code and lines, f"6: {' '.join(args)}: exit {p.returncode}, '{want}'")

shutil.rmtree(tmp, ignore_errors=True)
finish()
