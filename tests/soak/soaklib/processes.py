"""processes.py - the programs of a soak: pamhild and the controller (in
their network namespaces with --netns), stress-ng beside them; started,
stopped, and pamhild's exit summary and final ServerStatus read."""
import json
import os
import re
import shutil
import signal
import subprocess
import time

from .common import mono_ns

SUMMARY_RE = re.compile(
    r"(\d+) periods, (\d+) overruns \((\d+) periods skipped\), wake latency p50 ([\d.]+) p99 ([\d.]+) "
    r"max ([\d.]+) us, compute p50 ([\d.]+) p99 ([\d.]+) max ([\d.]+) us, (\d+) commands applied, "
    r"(\d+) superseded, (\d+) rejected, (\d+) safety trips, (\d+) states dropped")


def rss_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None



class Processes:
    """Every pamhild and controller incarnation (dicts, see start_server and
    start_controller) and the stress-ng of --stress."""

    def __init__(self, a, workdir, fifo, send_log):
        self.a = a
        self.workdir = workdir
        self.fifo = fifo
        self.send_log = send_log
        self.netns = None
        self.servers = []      # dicts: proc, pid, start, stop, log, last_status, final_status, summary
        self.controllers = []  # dicts: proc, start, killed, end, progress
        self.stress_proc = None

    # -- environment for each side
    def env_for(self, side):
        e = dict(os.environ)
        if self.netns:
            e["CYCLONEDDS_URI"] = "file://" + (self.netns.xml_srv if side == "srv" else self.netns.xml_ctl)
        return e

    def prefix_for(self, side):
        if not self.netns:
            return []
        return ["ip", "netns", "exec", self.netns.srv if side == "srv" else self.netns.ctl]

    def server_alive(self):
        return any(s["proc"].poll() is None for s in self.servers)

    def controller_alive(self):
        return any(c["proc"].poll() is None for c in self.controllers)

    def current_server(self):
        return self.servers[-1] if self.servers else None

    def start_server(self):
        a = self.a
        n = len(self.servers)
        cmd = self.prefix_for("srv") + [
            a.pamhild, "--domain", str(a.domain), "--rig-id", str(a.rig_id), "--rate", f"{a.rate:g}",
            "--cpu", str(a.rt_cpu), "--priority", str(a.priority), "--set", f"rt.comms_cpu={a.ctl_cpu}",
            "--record", self.fifo, "--set", f"safety.watchdog_timeout_s={a.watchdog:g}"]
        if a.max_age_ms:
            cmd += ["--set", f"server.command_max_age_ms={a.max_age_ms:g}"]
        for extra in a.server_set:
            cmd += ["--set", extra]
        logpath = os.path.join(self.workdir, f"pamhild-{n}.log")
        lf = open(logpath, "w")
        proc = subprocess.Popen(cmd, stdout=lf, stderr=subprocess.STDOUT, env=self.env_for("srv"))
        srv = {"index": n, "proc": proc, "pid": proc.pid, "log": logpath, "start_ns": mono_ns(),
               "stop_ns": None, "last_status": None, "final_status": None, "summary": None,
               "stopped_by": None, "cmd": cmd}
        self.servers.append(srv)
        t_give_up = time.monotonic() + 30
        while time.monotonic() < t_give_up:
            with open(logpath, errors="replace") as f:
                text = f.read()
            if "serving rig" in text:
                srv["rss_first"] = rss_kib(proc.pid)
                return srv
            if proc.poll() is not None:
                break
            time.sleep(0.05)
        raise RuntimeError(f"pamhild did not start (log {logpath}):\n{text}")

    def stop_server(self, srv, sig=signal.SIGTERM, query_status=True):
        if query_status and srv["proc"].poll() is None:
            st = self.pamctl_status()
            if st is not None:
                srv["final_status"] = st
        srv["rss_end"] = rss_kib(srv["pid"])
        srv["stopped_by"] = signal.Signals(sig).name
        if srv["proc"].poll() is None:
            srv["proc"].send_signal(sig)
        try:
            srv["proc"].wait(30)
        except subprocess.TimeoutExpired:
            srv["proc"].kill()
            srv["proc"].wait()
        srv["stop_ns"] = mono_ns()
        with open(srv["log"], errors="replace") as f:
            m = SUMMARY_RE.search(f.read())
        if m:
            v = [float(x) for x in m.groups()]
            srv["summary"] = {"periods": int(v[0]), "overruns": int(v[1]), "missed_periods": int(v[2]),
                              "wake_p50": v[3], "wake_p99": v[4], "wake_max": v[5], "compute_p50": v[6],
                              "compute_p99": v[7], "compute_max": v[8], "commands_applied": int(v[9]),
                              "commands_superseded": int(v[10]), "rejected": int(v[11]),
                              "safety_trips": int(v[12]), "states_dropped": int(v[13])}

    def pamctl_status(self):
        if not self.a.pamctl:
            return None
        cmd = self.prefix_for("srv") + [self.a.pamctl, "--domain", str(self.a.domain), "--rig-id",
                                        str(self.a.rig_id), "--timeout", "5", "status", "--json"]
        r = subprocess.run(cmd, capture_output=True, text=True, env=self.env_for("srv"))
        try:
            return json.loads(r.stdout) if r.returncode == 0 else None
        except ValueError:
            return None

    def start_controller(self):
        a = self.a
        n = len(self.controllers)
        cmd = self.prefix_for("ctl") + [
            a.controller, "--domain", str(a.domain), "--rig-id", str(a.rig_id), "--duration", "1e7",
            "--cpu", str(a.ctl_cpu), "--priority", str(a.ctl_priority), "--faults", a.faults,
            "--fault-every", f"{a.fault_every:g}", "--pause", f"{a.pause:g}", "--watchdog", f"{a.watchdog:g}",
            "--setpoint-hold", f"{a.setpoint_hold:g}", "--seed", str(a.seed + n), "--send-log", self.send_log]
        if a.no_lift_lower:
            cmd.append("--no-lift-lower")
        if a.stale_every:
            cmd += ["--stale-every", str(a.stale_every)]
        errlog = open(os.path.join(self.workdir, f"controller-{n}.err"), "w")
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=errlog, text=True, env=self.env_for("ctl"))
        c = {"index": n, "proc": proc, "start_ns": mono_ns(), "killed_ns": None, "end": None, "events": [],
             "progress": None,
             "log": os.path.join(self.workdir, f"controller-{n}.jsonl")}
        self.controllers.append(c)
        return c

    def stop_controller(self, c, sig=signal.SIGTERM):
        if c["proc"].poll() is None:
            c["proc"].send_signal(sig)
        try:
            c["proc"].wait(15)
        except subprocess.TimeoutExpired:
            c["proc"].kill()
            c["proc"].wait()
        if sig == signal.SIGKILL:
            c["killed_ns"] = mono_ns()

    def start_stress(self):
        if not self.a.stress:
            return
        if shutil.which("stress-ng") is None:
            raise RuntimeError("--stress needs stress-ng (apt-get install stress-ng)")
        self.stress_proc = subprocess.Popen(["stress-ng", "--cpu", str(self.a.stress), "--timeout", "0"],
                                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                            start_new_session=True)

    def stop_stress(self):
        if self.stress_proc and self.stress_proc.poll() is None:
            os.killpg(self.stress_proc.pid, signal.SIGTERM)
            try:
                self.stress_proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.stress_proc.pid, signal.SIGKILL)
                self.stress_proc.wait()

