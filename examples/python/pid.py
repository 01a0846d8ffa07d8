#!/usr/bin/python3
"""pid.py - the PID position controller of examples/pamhil-pid.c in Python,
on the pamhil package (docs/python.md): the arm position X_M held at
SETPOINT_M, or following the server's Reference where one is published
(with its velocity as the D term's feed-forward), through the proportional
valve (u in [-1, 1], anti-windup). The same gains, the same law (to the
last bit: examples/control_laws.c, operation for operation) and the same
sequence of commands and steps as the C example, so that in lockstep both
give the same trajectory. Works against pamhild in lockstep and sim mode.

    pid.py SETPOINT_M [--kp K] [--ki K] [--kd K] [--json]
           [--rig-id N] [--domain N] [--rate HZ] [--duration S] [--timeout S]
           [--priority N] [--security DIR/NAME] [--reset] [--loop listener|step]

Lockstep: one StepRequest per control step (rate_hz / --rate periods) with
its command, the loop on the DDS receive thread (Client.run_lockstep: no
thread woken per step, the faster one), or with --loop step on this thread
(Client.step_with per step). Sim: on every new PlantState, a command each
control period. Prints a summary at the end
(--json: one JSON object, the C example's keys). Exit 0, 1 no server (one
line on stderr), 2 bad usage, 130 interrupted (SIGINT).
"""
import argparse
import collections
import json
import math
import os
import sys
import time

try:
    import pamhil
except ImportError as e:
    sys.exit(f"pid.py: the pamhil package is not importable ({e}): install pamhil (meson install) "
             "or set PYTHONPATH to the source tree's python/")

SETPOINT_MAX_M = 2.0
REACHED_TOL_M = 0.01
EXIT_OK, EXIT_NO_SERVER, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class Pid:
    """examples/control_laws.c's PID: derivative on the measured velocity,
    the integral frozen while the output saturates in the direction the
    error pushes and kept only within integral_band_m of the set point."""

    def __init__(self, setpoint_m, kp, ki, kd):
        self.setpoint_m = setpoint_m
        self.kp, self.ki, self.kd = kp, ki, kd
        self.integral_m_s = 0.0
        self.integral_band_m = 0.05
        self.u_min, self.u_max = -1.0, 1.0
        self.saturated = False

    def _step(self, e, v_err, dt_s):
        u_free = self.kp * e + self.ki * self.integral_m_s - self.kd * v_err
        high, low = u_free > self.u_max, u_free < self.u_min
        if dt_s > 0.0 and abs(e) <= self.integral_band_m and not (high and e > 0.0) and not (low and e < 0.0):
            self.integral_m_s += e * dt_s
        u = self.kp * e + self.ki * self.integral_m_s - self.kd * v_err
        self.saturated = u > self.u_max or u < self.u_min
        return self.u_max if u > self.u_max else self.u_min if u < self.u_min else u

    def update(self, x_m, v_m_s, dt_s):
        """u toward the set point for the arm at x_m moving at v_m_s"""
        return self._step(self.setpoint_m - x_m, v_m_s, dt_s)

    def update_to(self, target_m, v_ref_m_s, x_m, v_m_s, dt_s):
        """u toward target_m with the velocity feed-forward v_ref_m_s"""
        return self._step(target_m - x_m, v_m_s - v_ref_m_s, dt_s)


class Track:
    """examples/pamhil_track.c: the error against the set point (or the
    Reference) over the run."""

    def __init__(self, setpoint_m, tol_m, keep=32768):
        self.setpoint_m, self.tol_m = setpoint_m, tol_m
        self.started = False
        self.reach_time_s = math.nan
        self.last_t_s = self.last_x_m = math.nan
        self.last_target_m = setpoint_m
        self.reference_samples = 0
        self.window = collections.deque(maxlen=keep)

    def add(self, t_s, x_m, ref):
        target = ref.position_m if ref is not None else self.setpoint_m
        if ref is not None:
            self.reference_samples += 1
        if not self.started:
            self.started = True
            self.t0_s, self.x0_m = t_s, x_m
            self.x_min_m = self.x_max_m = x_m
        e = target - x_m
        if math.isnan(self.reach_time_s) and abs(e) <= self.tol_m:
            self.reach_time_s = t_s - self.t0_s
        self.x_min_m = min(self.x_min_m, x_m)
        self.x_max_m = max(self.x_max_m, x_m)
        self.window.append((t_s, e))
        self.last_t_s, self.last_x_m, self.last_target_m = t_s, x_m, target

    def summary(self, window_s=1.0):
        target = self.last_target_m
        es = [e for t, e in self.window if not t < self.last_t_s - window_s]
        over = 0.0
        if self.started:
            over = max(0.0, self.x_max_m - target) if self.x0_m < target else max(0.0, target - self.x_min_m)
        return {
            "final_target_m": target,
            "final_position_m": self.last_x_m,
            "final_error_m": target - self.last_x_m,
            "rms_error_last_1s_m": math.sqrt(sum(e * e for e in es) / len(es)) if es else math.nan,
            "max_abs_error_last_1s_m": max(abs(e) for e in es) if es else math.nan,
            "reach_time_s": self.reach_time_s,
            "overshoot_m": over,
            "run_time_s": self.last_t_s - self.t0_s if self.started else 0.0,
            "window_samples": len(es),
        }


class StepTimes:
    """Step round trips in examples/pamhil_steptime.c's histogram: 1 us bins
    below 1 ms, 100 us bins to 1 s; percentiles as the bin's upper edge."""

    FINE, COARSE = 1000, 9990

    def __init__(self):
        self.bins = [0] * (self.FINE + self.COARSE + 1)
        self.n = self.sum_ns = self.max_ns = 0

    def add(self, ns):
        us = ns // 1000
        i = us if us < self.FINE else min(self.FINE + (us - self.FINE) // 100, self.FINE + self.COARSE)
        self.bins[i] += 1
        self.n += 1
        self.sum_ns += ns
        if ns > self.max_ns:
            self.max_ns = ns

    def _edge_us(self, i):
        return float(i + 1) if i < self.FINE else float(self.FINE + (i - self.FINE + 1) * 100)

    def percentile(self, q):
        if self.n == 0:
            return math.nan
        need, seen = math.ceil(q * self.n), 0
        for i, c in enumerate(self.bins):
            seen += c
            if seen >= need:
                return self._edge_us(i)
        return self._edge_us(len(self.bins) - 1)

    def summary(self):
        return {"step_rtt_n": self.n,
                "step_rtt_mean_us": self.sum_ns / self.n / 1e3 if self.n else math.nan,
                "step_rtt_p50_us": self.percentile(0.50),
                "step_rtt_p99_us": self.percentile(0.99),
                "step_rtt_max_us": self.max_ns / 1e3 if self.n else math.nan}


def llround(x):
    """C's llround (half away from zero), for the period counts"""
    return int(math.floor(x + 0.5)) if x >= 0 else -int(math.floor(-x + 0.5))


class Run:
    """One controller run: the law, its statistics, the counts."""

    def __init__(self, a, status):
        self.a = a
        self.rate_hz = status.rate_hz
        self.mode = status.mode
        self.law = Pid(a.setpoint, a.kp, a.ki, a.kd)
        self.track = Track(a.setpoint, REACHED_TOL_M)
        self.steptimes = StepTimes()
        self.per = max(1, llround(self.rate_hz / a.rate))  # control every `per` plant periods
        self.total = llround(a.duration * self.rate_hz)    # periods of the run
        self.commands = self.steps = self.states = self.missing = self.tripped = 0
        self.last_seen = 0
        self.seq_start = None
        self.t_last_control = 0.0
        self.last_state = None

    def observe(self, s, ref):
        if self.last_seen and s.seq > self.last_seen + 1:
            self.missing += s.seq - self.last_seen - 1
        self.last_seen = s.seq
        self.states += 1
        self.last_state = s
        if s.safety_state != pamhil.SAFETY_NORMAL:
            self.tripped += 1
        self.track.add(s.t_sim_s, s.arm_position_m, ref)

    def start(self, s):
        self.seq_start = s.seq
        self.t_last_control = s.t_sim_s

    def control(self, s, ref):
        """the valve set point u for state s (the control law's turn)"""
        dt = s.t_sim_s - self.t_last_control  # 0 on the first: start() set it
        self.t_last_control = s.t_sim_s
        self.commands += 1
        if ref is not None:
            return self.law.update_to(ref.position_m, ref.velocity_m_s if ref.has_velocity else 0.0,
                                      s.arm_position_m, s.arm_velocity_m_s, dt)
        return self.law.update(s.arm_position_m, s.arm_velocity_m_s, dt)

    def left(self, s):
        """periods of the run still to go after state s"""
        return self.total - (s.seq - self.seq_start)


def reset_period(s, rate_hz):
    """the period at which plant time last restarted"""
    return s.seq - llround(s.t_sim_s * rate_hz)


def reset_plant(c, run, lockstep):
    """PLANT_RESET and wait until a state shows it applied (as the C example:
    lockstep one HOLD period per step, at most 20)"""
    before = (c.step(1) if lockstep else c.latest(run.a.timeout)).seq
    c.reset_plant()
    give_up = time.monotonic() + run.a.timeout
    for _ in range(20 if lockstep else 1 << 62):
        s = c.step(1) if lockstep else c.latest(run.a.timeout)
        if reset_period(s, run.rate_hz) >= before:
            return
        if not lockstep and time.monotonic() >= give_up:
            break
    raise pamhil.Error("PLANT_RESET never applied")


def lockstep_loop(c, run):
    """one step_with per control step, timed"""
    PROP = pamhil.VALVE_PROPORTIONAL
    clock = time.perf_counter_ns
    s = c.step(1)  # one period under the first HOLD: the state to start from
    run.start(s)
    t0 = time.monotonic()
    while True:
        ref = c.reference()
        run.observe(s, ref)
        left = run.left(s)
        if left <= 0:
            break
        u = run.control(s, ref)
        t_send = clock()
        s = c.step_with(PROP, u, run.per if left > run.per else left)
        run.steptimes.add(clock() - t_send)
        run.steps += 1
    return time.monotonic() - t0


def listener_loop(c, run):
    """the same loop on the DDS receive thread (Client.run_lockstep)"""
    PROP = pamhil.VALVE_PROPORTIONAL
    clock = time.perf_counter_ns
    t_send = [0]
    t0 = [None]

    def turn(s, ref):
        if run.seq_start is None:  # the state after the first HOLD period: the loop starts here
            t0[0] = time.monotonic()
            run.start(s)
        else:
            run.steptimes.add(clock() - t_send[0])
        run.observe(s, ref)
        left = run.left(s)
        if left <= 0:
            return None
        u = run.control(s, ref)
        run.steps += 1
        t_send[0] = clock()
        return (PROP, u, run.per if left > run.per else left)

    c.run_lockstep(turn, 1)
    return time.monotonic() - t0[0] if t0[0] is not None else 0.0


def sim_loop(c, run):
    """on every new state; a command every `per` periods"""
    last_act = None
    t0 = time.monotonic()
    while True:
        s = c.latest(run.a.timeout)
        ref = c.reference()
        run.observe(s, ref)
        if run.seq_start is None:
            run.start(s)
            last_act = s.seq - run.per  # act on this first state
        if run.left(s) <= 0:
            break
        if s.seq - last_act >= run.per:
            last_act = s.seq
            c.valve(pamhil.VALVE_PROPORTIONAL, run.control(s, ref))
    return time.monotonic() - t0


def hold(c, lockstep):
    """HOLD first (sim: for 30 ms, as the C example, which also clears a DDS
    deadline a previous controller left missed)"""
    c.valve(pamhil.VALVE_HOLD)
    end = time.monotonic() + (0.0 if lockstep else 0.030)
    while time.monotonic() < end:
        time.sleep(0.005)
        c.valve(pamhil.VALVE_HOLD)


def report(run, loop_wall_s, as_json):
    s = run.track.summary()
    plant_s = (run.last_seen - run.seq_start) / run.rate_hz if run.seq_start is not None else 0.0
    mode = {pamhil.MODE_SIM: "sim", pamhil.MODE_LOCKSTEP: "lockstep"}.get(run.mode, "rig")
    rtf = plant_s / loop_wall_s if loop_wall_s > 0 else math.nan
    st = run.steptimes.summary()
    if as_json:
        out = {"controller": "pid.py", "mode": mode, "server_rate_hz": run.rate_hz, "setpoint_m": run.a.setpoint,
               "reference": run.track.reference_samples > 0, "reference_states": run.track.reference_samples}
        out.update({k: v for k, v in s.items() if k != "window_samples"})
        out.update({"loop_wall_s": loop_wall_s, "real_time_factor": rtf})
        out.update(st)
        out.update({"commands_sent": run.commands, "steps": run.steps, "states": run.states,
                    "states_missing": run.missing, "tripped_states": run.tripped})
        print(json.dumps({k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                          for k, v in out.items()}), flush=True)
        return
    print(f"pid.py on pamhild ({mode}, {run.rate_hz:.0f} Hz): set point {run.a.setpoint:.4f} m, "
          f"{s['run_time_s']:.2f} s of plant time")
    if run.track.reference_samples:
        print(f"  following the server's Reference in {run.track.reference_samples} states "
              f"(final set point {s['final_target_m']:.4f} m)")
    print(f"  final position         {s['final_position_m']:.4f} m (error {s['final_error_m']:+.4f} m)")
    print(f"  RMS error, last 1 s    {s['rms_error_last_1s_m']:.4f} m (worst {s['max_abs_error_last_1s_m']:.4f} m, "
          f"{s['window_samples']} states)")
    reach = "never" if math.isnan(s["reach_time_s"]) else f"after {s['reach_time_s']:.3f} s"
    print(f"  within {REACHED_TOL_M:.3f} m          {reach}")
    print(f"  overshoot              {s['overshoot_m']:.4f} m")
    print(f"  commands sent          {run.commands} ({run.steps} steps, {run.states} states, {run.missing} missing)")
    if st["step_rtt_n"]:
        print(f"  lockstep               {loop_wall_s:.2f} s wall, {rtf:.1f}x real time; step round trip "
              f"p50 {st['step_rtt_p50_us']:.0f} us, p99 {st['step_rtt_p99_us']:.0f} us")
    if run.tripped:
        print(f"  WARNING: the safety layer was tripped in {run.tripped} states")
    sys.stdout.flush()


def bounded(name, lo, hi, integer=False):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            v = math.nan
        if not (math.isfinite(v) and lo <= v <= hi) or (integer and v != math.floor(v)):
            raise argparse.ArgumentTypeError(f"{name} = '{text}': must be {'an integer' if integer else 'a number'} "
                                             f"in [{lo:g}, {hi:g}]")
        return int(v) if integer else v
    return parse


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="pid.py", description="PID position control of the arm X_M over pamhil")
    ap.add_argument("setpoint", metavar="SETPOINT_M", type=bounded("SETPOINT_M", 0.0, SETPOINT_MAX_M),
                    help=f"arm position set point [m], [0, {SETPOINT_MAX_M:g}]")
    ap.add_argument("--kp", type=bounded("--kp", 0, 1000), default=20.0, help="1/m (default 20)")
    ap.add_argument("--ki", type=bounded("--ki", 0, 1000), default=4.0, help="1/(m s) (default 4)")
    ap.add_argument("--kd", type=bounded("--kd", 0, 1000), default=1.0, help="s/m, on X_M' (default 1)")
    ap.add_argument("--json", action="store_true", help="the summary as one JSON object")
    ap.add_argument("--rig-id", type=bounded("--rig-id", 0, 2**32 - 1, True), default=1)
    ap.add_argument("--domain", type=bounded("--domain", 0, 2**32 - 1, True), default=0)
    ap.add_argument("--rate", type=bounded("--rate HZ", 100, 10000), default=1000.0, help="control rate [Hz]")
    ap.add_argument("--duration", type=bounded("--duration S", 0.01, 86400), default=5.0, help="plant time [s]")
    ap.add_argument("--timeout", type=bounded("--timeout S", 0.1, 3600), default=5.0,
                    help="discovery, and the longest silence of the server [s]")
    ap.add_argument("--priority", type=bounded("--priority", 1, 99, True), default=0,
                    help="SCHED_FIFO priority of the controller")
    ap.add_argument("--security", metavar="DIR/NAME", help="DDS Security identity (pamhil-keys)")
    ap.add_argument("--reset", action="store_true", help="start with a plant reset")
    ap.add_argument("--loop", choices=("listener", "step"), default="listener",
                    help="lockstep: the loop on the DDS receive thread (run_lockstep, default) or on this one "
                         "(step_with per step)")
    a = ap.parse_args(argv)
    if a.security == "":
        ap.error("--security needs DIR/NAME (made by pamhil-keys add)")
    return a


def main(argv):
    a = parse_args(argv)
    if a.priority:
        try:  # before DDS starts its threads, so that they inherit it
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(a.priority))
        except OSError as e:
            print(f"pid.py: SCHED_FIFO priority {a.priority} refused ({e.strerror}): normal priority",
                  file=sys.stderr)
    try:
        with pamhil.Client(domain=a.domain, rig_id=a.rig_id, security=a.security, timeout_s=a.timeout) as c:
            status = c.wait_server()
            if not status.rate_hz > 0.0:
                raise pamhil.Error(f"server rate {status.rate_hz:g} Hz: must be > 0")
            lockstep = status.mode == pamhil.MODE_LOCKSTEP
            run = Run(a, status)
            # sim: a tripped safety layer blocks the first command, which the
            # library confirms; the reset comes first there
            if a.reset and not lockstep:
                reset_plant(c, run, lockstep)
            hold(c, lockstep)
            if a.reset and lockstep:
                reset_plant(c, run, lockstep)
            loop = (listener_loop if a.loop == "listener" else lockstep_loop) if lockstep else sim_loop
            wall_s = loop(c, run)
            if not lockstep:
                c.valve(pamhil.VALVE_HOLD)  # leave the valve closed rather than in the last command
    except pamhil.Error as e:
        print(f"pid.py: {e}", file=sys.stderr)
        return EXIT_NO_SERVER
    except KeyboardInterrupt:
        print("pid.py: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    report(run, wall_s, a.json)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
