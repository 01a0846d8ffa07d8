#!/usr/bin/env python3
"""pamhil-bridge against a client no one here wrote: the npm
@foxglove/ws-protocol FoxgloveClient (issue 12).

1. While the example PID controller moves the plant, the Foxglove client
   subscribes to /rig1/pamhil_PlantState and `pamctl record` reads the same
   topic over DDS in the same run: every state both saw has the same seq and
   the same value in every field (both print %.17g); the messageData
   timestamp is the plant time; the schema names every field.
2. Services (record start of a name in pamhild's record_dir, a second start
   refused while it runs, stop, a path refused with pamhild's reason, plant
   reset, safety reset refused while the watchdog cause is present, then
   accepted) reply with what pamhild did, as its ServerStatus answers;
   malformed calls fail with a message.
3. clientPublish with --allow-publish: a ValveCommand published over the
   bridge is applied (PlantState.last_valve_seq, commands_applied); bad
   publishes get status errors. Without --allow-publish: no clientPublish
   capability, the advertise is refused with a status error, nothing applied."""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from harness import (PAMCTL, PID, Bridge, Server, check, finish, js_ready, node,  # noqa: E402
                     read_csv)

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 74
port = 18700 + domain
tmp = tempfile.mkdtemp(prefix="pamhil-bridge-fox-")
js_ready()

# CSV column of each PlantState field (docs/topics.md, Recording)
COLUMN = {"seq": "period", "t_sim_s": "t_s", "damper_engaged": "damper"}

srv = Server(["--rate", "1000", "--set", "safety.watchdog_timeout_s=0.5", "--set", f"log.record_dir={tmp}"],
             domain)
if not check(srv.wait_ready(), "pamhild started"):
    finish()
br = Bridge(domain, port, ["--allow-publish"])
if not check(br.wait_ready(), "pamhil-bridge started"):
    srv.stop()
    finish()

# 1. the same states over WebSocket and over DDS
pid = subprocess.Popen([PID, "0.7", "--domain", str(domain), "--duration", "30"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
csv_path = os.path.join(tmp, "dds.csv")
rec = subprocess.Popen([PAMCTL, "--domain", str(domain), "--timeout", "20", "record", csv_path, "--for", "4s"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
ws_path = os.path.join(tmp, "ws.jsonl")
got = node("bridge_compare.mjs", br.url, 1, 3, ws_path)
rec_out, _ = rec.communicate(timeout=60)
print(rec_out)
pid.terminate()
pid.wait()
check(got is not None and rec.returncode == 0, f"both readers ran (pamctl record exit {rec.returncode})")
if got is not None and rec.returncode == 0:
    rows = {int(r["period"]): r for r in read_csv(csv_path)}
    msgs = [json.loads(line) for line in open(ws_path) if line.strip()]
    seqs = [m["seq"] for m in msgs]
    print(f"# {len(msgs)} states over the bridge (seq {seqs[0]}..{seqs[-1]}), {len(rows)} over DDS", flush=True)
    check(len(msgs) >= 2000, f"the Foxglove client decoded {len(msgs)} PlantStates in 3 s at 1 kHz (>= 2000)")
    check(all(b > a for a, b in zip(seqs, seqs[1:])), "seqs strictly increasing over the bridge")
    both = [m for m in msgs if m["seq"] in rows]
    check(len(both) >= 0.9 * len(msgs), f"{len(both)} of {len(msgs)} states seen by both readers (>= 90 %)")
    bad = []
    for m in both:
        row = rows[m["seq"]]
        for k, v in m.items():
            if k == "rig_id":
                continue
            col = COLUMN.get(k, k)
            want = float(row[col]) if isinstance(v, float) else int(row[col])
            if want != (int(v) if isinstance(v, bool) else v):
                bad.append((m["seq"], k, v, row[col]))
    check(not bad, f"every field of every common state equal (first mismatches: {bad[:3]})")
    moving = sum(1 for m in both if abs(m["arm_velocity_m_s"]) > 1e-3)
    check(moving > 100, f"the plant moved during the comparison ({moving} states with X_M' != 0)")
    check(got["stamp_ok"] == got["count"], f"messageData timestamp = plant time in {got['stamp_ok']} of {got['count']}")
    check(got["time_ops"] > 10, f"time ops (capability time): {got['time_ops']}")
    props = set(got["schema"]["properties"])
    check(props == set(msgs[0]), f"the JSON Schema names exactly the message's fields ({len(props)})")
    check(got["schema"]["title"] == "pamhil::PlantState", "schema title pamhil::PlantState")
    check("/rig1/pamhil_SafetyEvent" in got["channels"] and "/bridge/stats" in got["channels"],
          f"a channel per topic: {len(got['channels'])} channels")

# 2 + 3. services and clientPublish allowed
r = node("bridge_services.mjs", br.url, 1, "server.csv", 1)
check(r is not None, "services client ran")
if r is not None:
    check("clientPublish" in r["capabilities"], f"capabilities with --allow-publish: {r['capabilities']}")
    check(r["record_start"]["ok"] and r["record_start"]["outcome"] == "recording" and r["status_recording_after_start"],
          f"record_start: {r['record_start']['message']}")
    check(os.path.exists(os.path.join(tmp, "server.csv")), "pamhild wrote the recording the service asked for")
    again = r["record_start_again"]
    check(not again["ok"] and again["outcome"] == "refused" and "a recording is running: server.csv" in
          again.get("reason", "") and "RECORD_STOP first" in again["message"],
          f"a second record_start while recording refused with pamhild's reason: {again}")
    check(not os.path.exists(os.path.join(tmp, "again-server.csv")), "the refused second recording not created")
    check(r["record_stop"]["ok"] and not r["status_recording_after_stop"], f"record_stop: {r['record_stop']['message']}")
    rp = r["record_path"]
    check(not rp["ok"] and rp["outcome"] == "refused" and "not a path" in rp.get("reason", ""),
          f"a path refused by pamhild, its reason in the response: {rp}")
    check(not os.path.exists("/tmp/pamhil-bridge-escape.csv"), "nothing created outside the record directory")
    check("{\"name\": NAME}" in r["bad_request"], f"a request without name refused: {r['bad_request']}")
    check("takes no fields" in r["bad_field"], f"an unknown request field refused: {r['bad_field']}")
    check(r["plant_reset"]["ok"] and r["t_after_reset"] < 1.0, f"plant_reset: {r['plant_reset']['message']} "
          f"(plant time {r['t_after_reset']:.3f} s after it)")
    check(r["valve_applied"] and r["commands_applied_delta"] == 1,
          f"a published ValveCommand applied (last_valve_seq {r['last_valve_seq']}, "
          f"commands_applied +{r['commands_applied_delta']})")
    check(not r["publish_statuses"], f"no status error for a good publish: {r['publish_statuses']}")
    msgs = [s["message"] for s in r["bad_publish_statuses"]]
    check(len(msgs) == 3 and all(s["level"] == 2 for s in r["bad_publish_statuses"]),
          f"three bad publishes, three status errors: {msgs}")
    check(r.get("trip_cause") == 3, f"the watchdog tripped after the one command (cause {r.get('trip_cause')})")
    sr = r.get("safety_reset_tripped") or {}
    check(sr.get("ok") is False and sr.get("outcome") == "refused" and r.get("state_after_refused") == 1,
          f"safety_reset with the watchdog cause present: {sr.get('message')}")
    check(r["safety_reset"]["ok"] and r["final_safety_state"] == 0, f"safety_reset: {r['safety_reset']['message']}")
br.stop()
check(br.returncode == 0, f"pamhil-bridge exit status {br.returncode}")
check("malformed requests" in br.text(), "the bridge's summary line")

# 3. without --allow-publish
br = Bridge(domain, port)
check(br.wait_ready(), "pamhil-bridge (read-only) started")
r = node("bridge_services.mjs", br.url, 1, "server2.csv", 0)
check(r is not None, "read-only client ran")
if r is not None:
    check("clientPublish" not in r["capabilities"], f"capabilities without --allow-publish: {r['capabilities']}")
    msgs = [s["message"] for s in r["publish_statuses"]]
    check(any("without --allow-publish" in m for m in msgs) and all(s["level"] == 2 for s in r["publish_statuses"]),
          f"the advertise refused with a status error: {msgs}")
    check(not r["valve_applied"] and r["commands_applied_delta"] == 0, "nothing applied from the read-only bridge")
    check(r["record_start"]["ok"], "services work read-only too")
br.stop()
srv.stop()
if br.returncode != 0 or srv.returncode != 0:
    br.dump()
    srv.dump()
check(srv.returncode == 0, f"pamhild exit status {srv.returncode}")
finish()
