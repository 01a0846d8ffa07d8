"""The structs of <pamhil/client.h> as ctypes Structures.

Each mirrors its C struct field for field, in the same order and with the
same C types, so ctypes lays it out as the C compiler does
(tests/python/test_layout.py compiles a program that prints the C offsets
and compares them with these). The attribute names are the IDL's
(idl/pamhil.idl), units in the names: SI, pressures in gauge MPa.
"""
import ctypes

from . import _constants as k

__all__ = ["Options", "State", "Timing", "Status", "SafetyEvent", "Reference", "StepReply"]


def _plain(v):
    """a field value as plain Python: arrays as lists, structs as dicts, char arrays as str"""
    if isinstance(v, _Record):
        return v.as_dict()
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, ctypes.Array):
        return [_plain(x) for x in v]
    return v


class _Record(ctypes.Structure):
    """A C struct with the conveniences of a record: as_dict(), a readable
    repr and equality by value."""

    def as_dict(self):
        """The fields as a dict of plain Python values (JSON-ready)."""
        return {name: _plain(getattr(self, name)) for name, _ in self._fields_}

    def __repr__(self):
        inner = ", ".join(f"{n}={_plain(getattr(self, n))!r}" for n, _ in self._fields_)
        return f"{type(self).__name__}({inner})"

    def __eq__(self, other):
        return type(self) is type(other) and self.as_dict() == other.as_dict()

    __hash__ = None


class Options(ctypes.Structure):
    """struct pamhil_client_options (built by Client from its arguments)."""

    _fields_ = [
        ("domain", ctypes.c_uint32),
        ("rig_id", ctypes.c_uint32),
        ("security", ctypes.c_char_p),
        ("timeout_s", ctypes.c_double),
        ("readers", ctypes.c_uint32),  # 0: the library's default readers
    ]


class State(_Record):
    """PlantState (struct pamhil_state): the plant after one period.

    seq is the period index, t_sim_s the plant time [s]; x_m the muscle
    contraction, arm_position_m the arm position X_M; pressure_MPa_gauge the
    bladder pressure; valve_mode / valve_u the command applied this period;
    safety_state / safety_cause (SAFETY_*, CAUSE_*); last_valve_seq /
    last_operator_seq the server's echo of the newest commands applied."""

    _fields_ = [
        ("rig_id", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("t_sim_s", ctypes.c_double),
        ("t_mono_ns", ctypes.c_int64),
        ("x_m", ctypes.c_double),
        ("v_m_s", ctypes.c_double),
        ("a_m_s2", ctypes.c_double),
        ("pressure_MPa_gauge", ctypes.c_double),
        ("force_N", ctypes.c_double),
        ("arm_position_m", ctypes.c_double),
        ("arm_velocity_m_s", ctypes.c_double),
        ("arm_accel_m_s2", ctypes.c_double),
        ("load_kg", ctypes.c_double),
        ("operator_force_N", ctypes.c_double),
        ("valve_mode", ctypes.c_int32),
        ("valve_u", ctypes.c_double),
        ("damper_engaged", ctypes.c_bool),
        ("safety_state", ctypes.c_int32),
        ("safety_cause", ctypes.c_int32),
        ("last_valve_seq", ctypes.c_uint64),
        ("last_operator_seq", ctypes.c_uint64),
        ("faults", ctypes.c_uint32),
        ("measured", ctypes.c_bool),
        ("residual_x_m", ctypes.c_double),
        ("residual_pressure_MPa", ctypes.c_double),
    ]


class Timing(_Record):
    """TimingStats (struct pamhil_timing) [us]."""

    _fields_ = [
        ("min_us", ctypes.c_double),
        ("mean_us", ctypes.c_double),
        ("p50_us", ctypes.c_double),
        ("p99_us", ctypes.c_double),
        ("max_us", ctypes.c_double),
    ]


class Status(_Record):
    """ServerStatus (struct pamhil_status): the server's mode (MODE_*) and
    rate, its timing, counters (rejected[REJECT_*]), safety state, the answer
    to the newest ServerCommand (command_seq, command_status, command_reason)
    and last_disturbance_seq, the echo of the newest Disturbance."""

    _fields_ = [
        ("rig_id", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("rate_hz", ctypes.c_double),
        ("mode", ctypes.c_int32),
        ("uptime_s", ctypes.c_double),
        ("t_sim_s", ctypes.c_double),
        ("periods", ctypes.c_uint64),
        ("overruns", ctypes.c_uint64),
        ("missed_periods", ctypes.c_uint64),
        ("wake_latency", Timing),
        ("compute", Timing),
        ("commands_applied", ctypes.c_uint64),
        ("commands_superseded", ctypes.c_uint64),
        ("rejected", ctypes.c_uint64 * k.REJECT_COUNT),
        ("safety_state", ctypes.c_int32),
        ("safety_cause", ctypes.c_int32),
        ("safety_trips", ctypes.c_uint64),
        ("rt_scheduling", ctypes.c_bool),
        ("recording", ctypes.c_bool),
        ("states_dropped", ctypes.c_uint64),
        ("reference_replayed", ctypes.c_bool),
        ("command_seq", ctypes.c_uint64),
        ("command_status", ctypes.c_int32),
        ("command_reason", ctypes.c_char * 129),
        ("secured", ctypes.c_bool),
        ("insecure", ctypes.c_bool),
        ("residual_x_p99_m", ctypes.c_double),
        ("residual_pressure_p99_MPa", ctypes.c_double),
        ("residual_samples", ctypes.c_uint64),
        ("last_disturbance_seq", ctypes.c_uint64),
    ]


class SafetyEvent(_Record):
    """SafetyEvent (struct pamhil_safety_event): one safety transition,
    from_state -> to_state (SAFETY_*) for cause (CAUSE_*), with the values at
    the trip and the monitored value (detail) against its bound."""

    _fields_ = [
        ("rig_id", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("period", ctypes.c_uint64),
        ("t_sim_s", ctypes.c_double),
        ("t_mono_ns", ctypes.c_int64),
        ("from_state", ctypes.c_int32),
        ("to_state", ctypes.c_int32),
        ("cause", ctypes.c_int32),
        ("actions", ctypes.c_int32),
        ("arm_position_m", ctypes.c_double),
        ("arm_velocity_m_s", ctypes.c_double),
        ("arm_accel_m_s2", ctypes.c_double),
        ("pressure_MPa_gauge", ctypes.c_double),
        ("load_estimate_kg", ctypes.c_double),
        ("detail", ctypes.c_double),
        ("bound", ctypes.c_double),
        ("faults", ctypes.c_uint32),
        ("fault_time_s", ctypes.c_double),
    ]


class Reference(_Record):
    """Reference (struct pamhil_reference): the arm position set point
    position_m that holds from plant time t_from_s, with the velocity
    feed-forward velocity_m_s when has_velocity."""

    _fields_ = [
        ("rig_id", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("t_from_s", ctypes.c_double),
        ("position_m", ctypes.c_double),
        ("velocity_m_s", ctypes.c_double),
        ("has_velocity", ctypes.c_bool),
    ]


class StepReply(_Record):
    """StepReply (struct pamhil_step_reply): period and t_sim_s after a
    lockstep step; status 0, or < 0: refused (cause -status - 1, REJECT_*)."""

    _fields_ = [
        ("rig_id", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("period", ctypes.c_uint64),
        ("t_sim_s", ctypes.c_double),
        ("status", ctypes.c_int32),
    ]
