"""test_client.py DOMAIN - the pamhil package against pamhild: lockstep on
DOMAIN (steps, the step with its command and reply, the listener loop and an
exception out of it, a Disturbance, a plant reset, a refused ServerCommand,
a safety trip seen by the event callback and by last_event, the safety
reset), then sim on DOMAIN + 1 (latest, valve, a step refused outside
lockstep). Behaviour only: no time is asserted.

usage: /usr/bin/python3 tests/python/test_client.py DOMAIN   (meson test python_client)
"""
import json
import os
import signal
import subprocess
import sys
import threading

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "integration"))
import harness  # noqa: E402
from harness import check, finish  # noqa: E402

import pamhil  # noqa: E402

DOMAIN = int(sys.argv[1]) if len(sys.argv) > 1 else 114
PID = os.path.join(harness.SOURCE, "examples", "python", "pid.py")


def expect_error(what, call):
    try:
        call()
    except pamhil.Error as e:
        check(bool(str(e)) and "\n" not in str(e), f"{what}: pamhil.Error: {e}")
        return str(e)
    check(False, f"{what}: no pamhil.Error")
    return ""


def lockstep(domain):
    srv = harness.Server(["--mode", "lockstep", "--rate", "1000"], domain)
    if not check(srv.wait_ready(), "pamhild --mode lockstep is up"):
        return
    try:
        with pamhil.Client(domain=domain, rig_id=1, timeout_s=20.0) as c:
            st = c.wait_server()
            check(isinstance(st, pamhil.Status) and st.mode == pamhil.MODE_LOCKSTEP and st.rate_hz == 1000.0
                  and st.rig_id == 1, f"wait_server: mode {st.mode}, {st.rate_hz:g} Hz, rig {st.rig_id}")
            check(c.mode == pamhil.MODE_LOCKSTEP, f"mode {c.mode}")
            print(f"library {pamhil.version()}, status {st.as_dict()['seq']}", flush=True)

            c.valve(pamhil.VALVE_HOLD)
            s0 = c.step(1)
            s1 = c.step(5)
            check(isinstance(s1, pamhil.State) and s1.seq == s0.seq + 5,
                  f"step(5): seq {s0.seq} -> {s1.seq}, t_sim_s {s0.t_sim_s:.4f} -> {s1.t_sim_s:.4f}")
            check(abs(s1.t_sim_s - s0.t_sim_s - 0.005) < 1e-9, "step(5): 5 ms of plant time")

            # (within the watchdog's time-out: in lockstep it counts plant periods)
            s2 = c.step_with(pamhil.VALVE_FILL, 0.0, 50)
            r = c.last_reply
            check(r.status == 0 and r.period == s2.seq and r.t_sim_s == s2.t_sim_s,
                  f"step_with(FILL, 50): reply status {r.status}, period {r.period} = state seq {s2.seq}")
            check(s2.valve_mode == pamhil.VALVE_FILL and s2.pressure_MPa_gauge > s1.pressure_MPa_gauge,
                  f"FILL applied: valve_mode {s2.valve_mode}, p {s1.pressure_MPa_gauge:.4f} -> "
                  f"{s2.pressure_MPa_gauge:.4f} MPa")
            s3 = c.step_with(pamhil.VALVE_PROPORTIONAL, -0.25, 1)
            check(s3.valve_mode == pamhil.VALVE_PROPORTIONAL and s3.valve_u == -0.25 and s3.last_valve_seq > 0,
                  f"PROPORTIONAL -0.25 applied (valve_u {s3.valve_u}, echo seq {s3.last_valve_seq})")
            expect_error("step_with u = 2 (out of [-1, 1])", lambda: c.step_with(pamhil.VALVE_PROPORTIONAL, 2.0))
            s3 = c.step_with(pamhil.VALVE_HOLD, 0.0, 1)
            check(s3.valve_mode == pamhil.VALVE_HOLD, "a step after the refused one runs")

            c.disturb(pamhil.FAULT_LOAD_CHANGE, -1.0, 42.0)
            s4 = c.step(1)
            check(s4.load_kg == 42.0, f"disturb(LOAD_CHANGE 42 kg): load_kg {s4.load_kg}")
            st = c.status()
            check(st.last_disturbance_seq > 0, f"status: last_disturbance_seq {st.last_disturbance_seq}")
            check(isinstance(c.resends, int), f"resends: {c.resends}")
            st2 = c.status_after(st.seq)
            check(st2.seq > st.seq, f"status_after({st.seq}): seq {st2.seq}")
            c.flush(5.0)
            check(True, "flush: every sample written acknowledged")

            c.operator_force(15.0)
            s5 = c.step(1)
            check(s5.operator_force_N == 15.0, f"operator_force(15): operator_force_N {s5.operator_force_N}")
            c.operator_force(0.0)

            c.reset_plant()
            for _ in range(20):
                s6 = c.step(1)
                if s6.t_sim_s < 0.01:
                    break
            check(s6.t_sim_s < 0.01, f"reset_plant: t_sim_s back to {s6.t_sim_s:.4f} (load {s6.load_kg} kg)")

            msg = expect_error("RECORD_START without a record_dir", lambda: c.server_command(
                pamhil.SERVER_RECORD_START, "x.csv", timeout_s=10.0))
            check("record" in msg.lower(), "its reason is the server's")

            # the listener loop: 50 steps of 2 periods, then stop
            seen = []

            def turn(s, ref):
                seen.append((s.seq, ref))
                return None if len(seen) > 50 else (pamhil.VALVE_PROPORTIONAL, 0.1, 2)

            c.run_lockstep(turn, first_periods=3)
            steps = [b[0] - a[0] for a, b in zip(seen, seen[1:])]
            check(len(seen) == 51 and set(steps) == {2}, f"run_lockstep: {len(seen)} calls, seq steps {set(steps)}")
            check(all(ref is None for _, ref in seen), "no Reference without a stimulus")
            s7 = c.step(1)
            check(s7.seq == seen[-1][0] + 1, f"step() after run_lockstep: seq {s7.seq}")

            def boom(s, ref):
                raise ValueError("from the control law")
            try:
                c.run_lockstep(boom)
                check(False, "an exception in run_lockstep's fn is raised")
            except ValueError as e:
                check(str(e) == "from the control law", f"an exception in fn is raised by run_lockstep: {e}")
            s8 = c.step(1)
            check(s8.seq > s7.seq, "the session steps on after it")

            # a safety trip: the load separates
            events = []
            got = threading.Event()

            def on_event(ev):
                events.append(ev)
                got.set()
            c.on_safety_event(on_event)
            for _ in range(300):
                c.step_with(pamhil.VALVE_FILL, 0.0, 1)
            c.disturb(pamhil.FAULT_LOAD_SEPARATION)
            s9 = None
            for _ in range(1000):
                s9 = c.step_with(pamhil.VALVE_HOLD, 0.0, 1)
                if s9.safety_state == pamhil.SAFETY_TRIPPED:
                    break
            check(s9.safety_state == pamhil.SAFETY_TRIPPED and s9.safety_cause == pamhil.CAUSE_LOAD_SEPARATION,
                  f"separation trips the safety layer: cause {pamhil.constant_name('CAUSE', s9.safety_cause)}")
            got.wait(20)
            trips = [e for e in events if e.to_state == pamhil.SAFETY_TRIPPED]
            check(bool(trips) and isinstance(trips[0], pamhil.SafetyEvent),
                  f"on_safety_event: {[(pamhil.constant_name('CAUSE', e.cause), e.period) for e in events]}")
            ev = c.last_event()
            check(ev is not None and ev.to_state == pamhil.SAFETY_TRIPPED,
                  f"last_event: {ev and pamhil.constant_name('CAUSE', ev.cause)}")
            c.on_safety_event(None)
            c.safety_reset()  # answered; the RT thread refuses it while the arm moves (docs/safety.md)
            c.reset_plant()   # at rest, and the safety layer reset
            s10 = None
            for _ in range(20):
                s10 = c.step_with(pamhil.VALVE_HOLD, 0.0, 1)
                if s10.safety_state == pamhil.SAFETY_NORMAL:
                    break
            check(s10.safety_state == pamhil.SAFETY_NORMAL, "safety_reset, reset_plant: NORMAL again")
        # the example at 100 Hz on the 1 kHz server: 10 periods a step
        r = subprocess.run([sys.executable, PID, "0.7", "--domain", str(domain), "--duration", "2", "--rate", "100",
                            "--reset", "--json", "--timeout", "20"], capture_output=True, text=True, timeout=300)
        check(r.returncode == 0, f"pid.py --rate 100 --reset in lockstep: exit {r.returncode} {r.stderr.strip()}")
        if r.returncode == 0:
            res = json.loads(r.stdout)
            check(res["steps"] == 200 and res["commands_sent"] == 200 and res["tripped_states"] == 0,
                  f"pid.py --rate 100: {res['steps']} steps of 10 periods, final X_M {res['final_position_m']:.4f} m")
        # Ctrl-C reaches the listener loop (the main thread waits inside the library meanwhile)
        watcher = pamhil.Client(domain=domain, timeout_s=20.0)  # reads ServerStatus only
        watcher.wait_server()
        for loop in ("listener", "step"):
            # a status sent after the last run ended (the newest held may be older)
            s0 = watcher.status()
            while watcher.status(5.0).seq < s0.seq + 2:
                threading.Event().wait(0.02)
            t_before = watcher.status().periods
            p = subprocess.Popen([sys.executable, PID, "0.5", "--domain", str(domain), "--duration", "3600",
                                  "--loop", loop, "--timeout", "20"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True)
            stepping = False
            for _ in range(600):  # until the server's status shows it stepping (or it ended)
                if p.poll() is not None:
                    break
                stepping = watcher.status(5.0).periods > t_before + 2000
                if stepping:
                    break
                threading.Event().wait(0.05)
            check(stepping, f"pid.py --loop {loop} --duration 3600 steps the plant")
            p.send_signal(signal.SIGINT)
            try:
                out, err = p.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                p.kill()
                out, err = p.communicate()
            check(p.returncode == 130 and "interrupted" in err,
                  f"pid.py --loop {loop}: SIGINT ends it (exit {p.returncode}, {err.strip()[-80:]!r})")
        watcher.close()
    finally:
        check(srv.stop() == 0, "pamhild stopped cleanly")


def sim(domain):
    srv = harness.Server(["--mode", "sim", "--rate", "500"], domain)
    if not check(srv.wait_ready(), "pamhild --mode sim is up"):
        return
    try:
        with pamhil.Client(domain=domain, timeout_s=20.0) as c:
            st = c.wait_server()
            check(st.mode == pamhil.MODE_SIM and st.rate_hz == 500.0, f"sim: mode {st.mode}, {st.rate_hz:g} Hz")
            c.valve(pamhil.VALVE_HOLD)
            a = c.latest(5.0)
            b = c.latest(5.0)
            check(b.seq > a.seq, f"latest: seq {a.seq} then {b.seq}")
            for _ in range(20):
                c.valve(pamhil.VALVE_HOLD)
                b = c.latest(5.0)
            check(b.valve_mode == pamhil.VALVE_HOLD and b.safety_state == pamhil.SAFETY_NORMAL,
                  f"HOLD applied, safety {b.safety_state}")
            expect_error("step() in sim mode", lambda: c.step(1))
            check(c.reference() is None, "no Reference without a stimulus")
        # the example in sim mode: a command every control period on the newest state (--reset: the
        # session above left the watchdog tripped)
        r = subprocess.run([sys.executable, PID, "0.6", "--domain", str(domain), "--duration", "2", "--rate", "250",
                            "--reset", "--json", "--timeout", "20"], capture_output=True, text=True, timeout=300)
        check(r.returncode == 0, f"pid.py in sim mode: exit {r.returncode} {r.stderr.strip()}")
        if r.returncode == 0:
            res = json.loads(r.stdout)
            # (a stalled machine skips control instants: only an upper bound is exact)
            check(res["mode"] == "sim" and res["steps"] == 0 and 0 < res["commands_sent"] <= 510,
                  f"pid.py in sim: {res['commands_sent']} commands at 250 Hz over 2 s, final X_M "
                  f"{res['final_position_m']:.4f} m")
    finally:
        check(srv.stop() == 0, "pamhild stopped cleanly")


lockstep(DOMAIN)
sim(DOMAIN + 1)
finish()
