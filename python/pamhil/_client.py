"""pamhil.Client: one session of a pamhild server over libpamhil-client."""
import ctypes
import math
import numbers
import os
import signal
import threading

from . import _lib
from . import _types as t
from ._errors import Error

_UINT32_MAX = 0xFFFFFFFF


def _integer(name, v, lo, hi):
    if isinstance(v, bool) or not isinstance(v, numbers.Integral):
        raise TypeError(f"{name} = {v!r}: must be an integer in [{lo}, {hi}]")
    if not lo <= v <= hi:
        raise ValueError(f"{name} = {v}: must be an integer in [{lo}, {hi}]")
    return int(v)


def _number(name, v, positive=False):
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise TypeError(f"{name} = {v!r}: must be a number")
    v = float(v)
    if positive and not (v > 0.0 and math.isfinite(v)):
        raise ValueError(f"{name} = {v!r}: must be a finite number > 0")
    return v


def _text(name, v):
    if v is None or v == "":
        return None
    if not isinstance(v, str):
        raise TypeError(f"{name} = {v!r}: must be a string or None")
    b = v.encode()
    if b"\0" in b:
        raise ValueError(f"{name} = {v!r}: must not contain a NUL character")
    return b


_kept = set()


def _keep_thread_state():
    """On a thread Python did not start (Cyclone's receive threads), ctypes
    makes a Python thread state for every callback and drops it after, with
    its frame stack (an mmap and a page fault each time): some 60 us a call
    here. One extra PyGILState_Ensure per thread, never released, keeps the
    thread's state for the life of the process (a few kB per DDS thread),
    and a callback then costs what it does on a Python thread."""
    tid = threading.get_ident()
    if tid not in _kept:
        _kept.add(tid)
        try:
            ctypes.pythonapi.PyGILState_Ensure()
        except AttributeError:  # not CPython: no such cost to save
            pass


class _Interrupts:
    """SIGINT while the main thread waits inside run_lockstep: Python runs
    its handler only once the C call returns, so the loop itself looks,
    every 64 calls, at a wake-up pipe the C-level handler writes to
    (signal.set_wakeup_fd). Not on other threads, nor when the program has
    a wake-up fd of its own."""

    def __init__(self):
        self.r = self.w = None
        if threading.current_thread() is not threading.main_thread():
            return
        r, w = os.pipe()
        os.set_blocking(r, False)
        os.set_blocking(w, False)
        try:
            old = signal.set_wakeup_fd(w, warn_on_full_buffer=False)
        except ValueError:
            old = None
        if old != -1:
            if old is not None:
                signal.set_wakeup_fd(old)
            os.close(r)
            os.close(w)
            return
        self.r, self.w = r, w

    def pending(self):
        if self.r is None:
            return False
        try:
            return signal.SIGINT in os.read(self.r, 64)
        except BlockingIOError:
            return False

    def close(self):
        if self.r is not None:
            signal.set_wakeup_fd(-1)
            os.close(self.r)
            os.close(self.w)
            self.r = None


def _copy(cls, p):
    """a Python-owned copy of the struct p points to (NULL: None)"""
    return cls.from_buffer_copy(p.contents) if p else None


class Client:
    """A session of a pamhild server: the DDS participant, its readers and
    writers (libpamhil-client, docs/client.md and docs/python.md).

        with pamhil.Client(domain=82, rig_id=3, timeout_s=5.0) as c:
            st = c.wait_server()
            s = c.step_with(pamhil.VALVE_PROPORTIONAL, 0.3)

    domain: the DDS domain id; rig_id: the server's rig (pamhild's default
    is 1); security: "DIR/NAME" of a pamhil-keys identity, or None;
    timeout_s: the discovery time-out, and that of every confirmed send
    unless a call takes its own. The library checks the bounds (an
    Error naming the field and the bound); the types are checked here.

    Every method raises pamhil.Error with the library's one-line reason
    when the call fails. A session is used by one thread at a time
    (callbacks of run_lockstep and on_safety_event run on a DDS thread)."""

    def __init__(self, domain=0, rig_id=1, security=None, timeout_s=5.0):
        self._c = None
        self._event_cb = None
        self.domain = _integer("domain", domain, 0, _UINT32_MAX)
        self.rig_id = _integer("rig_id", rig_id, 0, _UINT32_MAX)
        self.security = security
        self.timeout_s = _number("timeout_s", timeout_s, positive=True)
        self._lib = _lib.load()
        opts = t.Options(self.domain, self.rig_id, _text("security", security), self.timeout_s)
        err = ctypes.create_string_buffer(512)
        handle = self._lib.pamhil_client_open(ctypes.byref(opts), err, len(err))
        if not handle:
            raise Error(err.value.decode("utf-8", "replace") or "pamhil_client_open failed")
        self._c = handle
        self.last_reply = t.StepReply()
        # bound once: the lockstep loop calls these every period
        self._step_with_fn = self._lib.pamhil_client_step_with

    # -- the session -----------------------------------------------------

    def close(self):
        """Close the session (its DDS participant). Safe to call twice."""
        if self._c is not None:
            self._lib.pamhil_client_close(self._c)
            self._c = None
            self._event_cb = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def _handle(self):
        if self._c is None:
            raise Error("the session is closed")
        return self._c

    @property
    def error(self):
        """The last failure of a call on this session, one line ("" none yet)."""
        if self._c is None:
            return "the session is closed"
        return (self._lib.pamhil_client_error(self._c) or b"").decode("utf-8", "replace")

    def _check(self, rc):
        if rc != 0:
            raise Error(self.error or "libpamhil-client call failed")

    def _timeout(self, timeout_s):
        return self.timeout_s if timeout_s is None else _number("timeout_s", timeout_s, positive=True)

    # -- the server ------------------------------------------------------

    def wait_server(self, timeout_s=None):
        """Wait up to timeout_s (default: the session's) for the rig's
        ServerStatus; returns it (a pamhil.Status). After it the session knows
        the server's mode and rate."""
        st = t.Status()
        self._check(self._lib.pamhil_client_wait_server(self._handle(), self._timeout(timeout_s), ctypes.byref(st)))
        return st

    def status(self, timeout_s=None):
        """The newest ServerStatus (a pamhil.Status), waiting up to timeout_s
        for one if none came yet."""
        st = t.Status()
        self._check(self._lib.pamhil_client_status(self._handle(), self._timeout(timeout_s), ctypes.byref(st)))
        return st

    def status_after(self, seq, timeout_s=None):
        """The first ServerStatus with a seq above `seq` (a pamhil.Status),
        waiting up to timeout_s for it."""
        seq = _integer("seq", seq, 0, 2**64 - 1)
        st = t.Status()
        self._check(self._lib.pamhil_client_status_after(self._handle(), seq, self._timeout(timeout_s),
                                                         ctypes.byref(st)))
        return st

    def flush(self, timeout_s=None):
        """Wait up to timeout_s until every sample this session wrote is
        acknowledged by the readers matched."""
        self._check(self._lib.pamhil_client_flush(self._handle(), self._timeout(timeout_s)))

    @property
    def mode(self):
        """The server's mode (MODE_SIM, MODE_LOCKSTEP, MODE_RIG) from its
        newest status; None before one came."""
        m = self._lib.pamhil_client_mode(self._handle())
        return None if m < 0 else m

    # -- commands --------------------------------------------------------

    def valve(self, mode, u=0.0):
        """The valve command: VALVE_EXHAUST, VALVE_HOLD, VALVE_FILL, or
        VALVE_PROPORTIONAL with u in [-1, 1]. Sim / rig: sent at once (the
        writer's first command confirmed by the server's echo). Lockstep:
        held for the next step, which names it."""
        mode = _integer("mode", mode, -2**31, 2**31 - 1)
        self._check(self._lib.pamhil_client_valve(self._handle(), mode, _number("u", u)))

    def operator_force(self, force_N):
        """The operator's hand force on the load [N], up positive (as valve())."""
        self._check(self._lib.pamhil_client_operator_force(self._handle(), _number("force_N", force_N)))

    # -- lockstep --------------------------------------------------------

    def step(self, periods=1):
        """Lockstep: advance `periods` periods with the commands given so
        far; returns the state after them (a pamhil.State)."""
        periods = _integer("periods", periods, 1, _UINT32_MAX)
        s = t.State()
        self._check(self._lib.pamhil_client_step(self._handle(), periods, ctypes.byref(s)))
        return s

    def step_with(self, mode, u=0.0, periods=1):
        """Lockstep: the valve command (mode, u), then `periods` periods with
        it; returns the state after them (a pamhil.State). The step's
        StepReply is in self.last_reply. A refused step raises pamhil.Error
        (last_reply.status < 0)."""
        if periods.__class__ is not int or periods < 1 or periods > _UINT32_MAX:
            periods = _integer("periods", periods, 1, _UINT32_MAX)
        c = self._c
        if c is None:
            raise Error("the session is closed")
        s = t.State()
        try:
            rc = self._step_with_fn(c, mode, u, periods, ctypes.byref(s), ctypes.byref(self.last_reply))
        except ctypes.ArgumentError:
            _integer("mode", mode, -2**31, 2**31 - 1)
            _number("u", u)
            raise
        if rc != 0:
            self._check(rc)
        return s

    def run_lockstep(self, fn, first_periods=1):
        """Lockstep, the fastest loop: run on the DDS receive thread (no
        thread hand-off per step). After a first step of `first_periods`
        periods with HOLD, fn(state, reference) is called with every step's
        state (a pamhil.State) and the Reference that holds for it (a
        pamhil.Reference, or None) and returns the next command as
        (mode, u) or (mode, u, periods), or None to stop. fn must not call
        other methods of this session. An exception in fn stops the loop
        and is raised here; so does Ctrl-C (KeyboardInterrupt) on the main
        thread."""
        first_periods = _integer("first_periods", first_periods, 1, _UINT32_MAX)
        raised = []
        calls = [0]
        interrupts = _Interrupts()

        def call(ctx, sp, rp, mode_p, u_p, periods_p):
            _keep_thread_state()
            calls[0] += 1
            if calls[0] & 63 == 0 and interrupts.pending():
                raised.append(KeyboardInterrupt())
                return 1
            try:
                cmd = fn(_copy(t.State, sp), _copy(t.Reference, rp))
                if cmd is None:
                    return 1
                mode_p[0] = cmd[0]
                u_p[0] = cmd[1]
                periods_p[0] = cmd[2] if len(cmd) > 2 else 1
                return 0
            except BaseException as e:  # carried to the caller's thread
                raised.append(e)
                return 1

        cfn = _lib.LOCKSTEP_FN(call)
        try:
            rc = self._lib.pamhil_client_run_lockstep(self._handle(), first_periods, cfn, None)
        finally:
            interrupts.close()
        if raised:
            raise raised[0]
        self._check(rc)

    # -- sim / rig -------------------------------------------------------

    def latest(self, timeout_s=1.0):
        """Sim / rig: the newest state newer than the last one returned
        (a pamhil.State), waiting up to timeout_s for it."""
        s = t.State()
        self._check(self._lib.pamhil_client_latest(self._handle(), _number("timeout_s", timeout_s, True),
                                                   ctypes.byref(s)))
        return s

    def reference(self):
        """The Reference that holds for the state last returned (a
        pamhil.Reference), or None when none does (the controller's own set
        point holds). In lockstep with Status.reference_replayed a step has
        waited for it."""
        r = t.Reference()
        return r if self._lib.pamhil_client_reference(self._handle(), ctypes.byref(r)) == 0 else None

    # -- faults and server commands ----------------------------------------

    def disturb(self, kind, at_time_s=-1.0, value=0.0, channel=0):
        """A Disturbance: kind FAULT_*, applied at plant time at_time_s (< 0:
        at once), value in the kind's unit (kg, m, Pa, m^2), channel
        SENSOR_* for sensor faults. Returns once the server's
        ServerStatus.last_disturbance_seq confirms it."""
        kind = _integer("kind", kind, -2**31, 2**31 - 1)
        channel = _integer("channel", channel, -2**31, 2**31 - 1)
        self._check(self._lib.pamhil_client_disturb(self._handle(), kind, _number("at_time_s", at_time_s),
                                                    _number("value", value), channel))

    def server_command(self, kind, arg=None, timeout_s=None):
        """A ServerCommand (SERVER_*, arg for SERVER_RECORD_START), confirmed
        by its answer in ServerStatus; returns that status. Refused: Error
        with the server's reason."""
        kind = _integer("kind", kind, -2**31, 2**31 - 1)
        st = t.Status()
        self._check(self._lib.pamhil_client_server_command(self._handle(), kind, _text("arg", arg),
                                                           self._timeout(timeout_s), ctypes.byref(st)))
        return st

    def reset_plant(self):
        """ServerCommand PLANT_RESET: the plant back to rest, safety reset,
        faults cleared."""
        self._check(self._lib.pamhil_client_reset_plant(self._handle()))

    def safety_reset(self):
        """ServerCommand SAFETY_RESET."""
        self._check(self._lib.pamhil_client_safety_reset(self._handle()))

    @property
    def resends(self):
        """Diagnostics: the one-shot samples this session sent again (same
        seq, or a further probe) before the server's echo came (None: the
        library has no such count)."""
        fn = getattr(self._lib, "pamhil_client_resends", None)
        return None if fn is None else fn(self._handle())

    # -- safety events -----------------------------------------------------

    def last_event(self):
        """The newest SafetyEvent of the rig (a pamhil.SafetyEvent; also one
        from before the session), or None when none came."""
        ev = t.SafetyEvent()
        return ev if self._lib.pamhil_client_last_event(self._handle(), ctypes.byref(ev)) == 0 else None

    def on_safety_event(self, fn):
        """fn(event) for every SafetyEvent of the rig, on a DDS thread
        (None: no more calls). fn must not call methods of this session;
        it runs under the GIL on the thread that also brings the states,
        so keep it short (e.g. put the event on a queue.Queue)."""
        if fn is None:
            cfn = ctypes.cast(None, _lib.SAFETY_EVENT_FN)
        else:
            def call(ctx, ep):
                _keep_thread_state()
                fn(_copy(t.SafetyEvent, ep))
            cfn = _lib.SAFETY_EVENT_FN(call)
        self._check(self._lib.pamhil_client_on_safety_event(self._handle(), cfn, None))
        self._event_cb = cfn  # kept alive while the library may call it


def version():
    """libpamhil-client's version, e.g. "0.1.0"."""
    return _lib.load().pamhil_client_version().decode()
