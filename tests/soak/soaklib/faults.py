"""faults.py - the faults pamhil-soak injects itself on a schedule (the
controller injects its own fault slots, --faults): packet loss steps in the
controller's namespace (--loss), controller kills, server restarts."""
import re
import signal
import time

from .common import log, mono_ns


def parse_loss(text):
    """'T:PCT[!],...': from T s on, drop PCT % of the controller's UDP packets
    ('!': a watchdog trip is expected in that segment)"""
    steps = []
    for part in text.split(","):
        m = re.fullmatch(r"\s*([\d.]+)\s*:\s*(\d+)\s*(!?)\s*", part)
        if not m or int(m.group(2)) > 100:
            raise ValueError(f"--loss '{part}': expected T:PCT with PCT in [0, 100], '!' for an expected trip")
        steps.append((float(m.group(1)), int(m.group(2)), m.group(3) == "!"))
    steps.sort()
    return steps


class Schedule:
    """Due faults, checked once a tick of the soak's main loop."""

    def __init__(self, soak):
        a = soak.a
        self.soak = soak
        t0 = soak.t0
        self.next_kill = t0 + int(a.kill_controller_every * 1e9) if a.kill_controller_every else None
        self.next_restart = t0 + int(a.restart_server_every * 1e9) if a.restart_server_every else None
        self.loss_steps = list(soak.loss_schedule)

    def tick(self, now):
        a = self.soak.a
        while self.loss_steps and now >= self.soak.t0 + int(self.loss_steps[0][0] * 1e9):
            self.next_loss_step(now)
        if self.next_kill and now >= self.next_kill:
            self.kill_and_restart_controller()
            self.next_kill += int(a.kill_controller_every * 1e9)
        if self.next_restart and now >= self.next_restart:
            self.restart_server()
            self.next_restart += int(a.restart_server_every * 1e9)

    def next_loss_step(self, now):
        soak = self.soak
        t_s, pct, must_trip = self.loss_steps.pop(0)
        soak.netns.set_loss(pct)
        soak.new_segment(f"loss {pct}%" + (" (trip expected)" if must_trip else ""))
        log(f"[{(now - soak.t0) / 1e9:7.1f} s] packet loss {pct}% in and out of the controller's namespace")
        if must_trip:
            t_until = soak.t0 + int((self.loss_steps[0][0] if self.loss_steps else soak.a.duration) * 1e9) \
                + 2_000_000_000
            with soak.lock:
                soak.events.expect_trip("watchdog", now, t_until, True, f"loss {pct}%")

    def kill_and_restart_controller(self):
        soak = self.soak
        c = soak.procs.controllers[-1]
        t = mono_ns()
        log(f"[{(t - soak.t0) / 1e9:7.1f} s] SIGKILL controller pid {c['proc'].pid}; restart in "
            f"{soak.a.restart_delay:g} s")
        soak.procs.stop_controller(c, signal.SIGKILL)
        log(f"[{(mono_ns() - soak.t0) / 1e9:7.1f} s] controller pid {c['proc'].pid} gone")
        # a dead controller trips the watchdog (armed, no command for W): expected,
        # until the new one has reset it (discovery + rest + reset: a few s)
        with soak.lock:
            soak.events.expect_trip("watchdog", t, t + int((soak.a.restart_delay + 10) * 1e9), False,
                                    "controller killed")
        time.sleep(soak.a.restart_delay)
        soak.new_segment(f"controller #{len(soak.procs.controllers)}")
        soak.start_controller()

    def restart_server(self):
        soak = self.soak
        srv = soak.procs.servers[-1]
        how = soak.a.restart_server_signal
        if how == "alternate":  # term, kill, term, ...
            how = "term" if len(soak.procs.servers) % 2 == 1 else "kill"
        sig = signal.SIGKILL if how == "kill" else signal.SIGTERM
        t = mono_ns()
        log(f"[{(t - soak.t0) / 1e9:7.1f} s] {signal.Signals(sig).name} pamhild pid {srv['pid']}; restart in "
            f"{soak.a.restart_delay:g} s")
        soak.procs.stop_server(srv, sig, query_status=sig == signal.SIGTERM)
        time.sleep(soak.a.restart_delay)
        soak.new_segment(f"server #{len(soak.procs.servers)}")
        soak.procs.start_server()
