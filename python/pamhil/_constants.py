"""The wire constants of <pamhil/client.h> (idl/pamhil.idl's values) without
the PAMHIL_ prefix: pamhil.VALVE_PROPORTIONAL is PAMHIL_VALVE_PROPORTIONAL.
tests/python/test_package.py checks every one against the header."""

# ValveCommand.mode
VALVE_EXHAUST = 0
VALVE_HOLD = 1  # both ports closed
VALVE_FILL = 2
VALVE_PROPORTIONAL = 3  # u in [-1, 1]

# ServerStatus.mode
MODE_SIM = 0
MODE_LOCKSTEP = 1
MODE_RIG = 2

# Disturbance.kind
FAULT_LOAD_SEPARATION = 0  # load mass -> 0
FAULT_LOAD_CHANGE = 1  # load mass -> value [kg]
FAULT_SENSOR_BIAS = 2  # channel += value (m or Pa)
FAULT_SENSOR_STUCK = 3
FAULT_VALVE_STUCK = 4
FAULT_LEAK = 5  # leak orifice area value [m^2]
FAULT_CLEAR = 6
FAULT_SENSOR_NOISE = 7  # sigma = value (m or Pa)
FAULT_KIND_COUNT = 8

# Disturbance.channel
SENSOR_PRESSURE = 0
SENSOR_POSITION = 1

# safety state and causes
SAFETY_NORMAL = 0
SAFETY_TRIPPED = 1
CAUSE_NONE = 0
CAUSE_OVERSPEED = 1
CAUSE_LOAD_SEPARATION = 2
CAUSE_WATCHDOG = 3
CAUSE_PRESSURE_LIMIT = 4
CAUSE_STROKE_LIMIT = 5
CAUSE_POSITION_LIMIT = 6
CAUSE_CAN_HEARTBEAT = 7
CAUSE_CAN_BUS_OFF = 8
CAUSE_CAN_ERROR_PASSIVE = 9
CAUSE_CAN_STALE_PDO = 10
CAUSE_RESIDUAL = 11
CAUSE_COUNT = 12

# SafetyEvent.actions bits
ACTION_DAMPER = 1
ACTION_VALVE_HOLD = 2
ACTION_VALVE_SAFE = 4
ACTION_BLOCK_COMMANDS = 8

# ServerCommand.kind
SERVER_SAFETY_RESET = 0
SERVER_RECORD_START = 1  # arg: a file name in the server's [log] record_dir
SERVER_RECORD_STOP = 2
SERVER_PLANT_RESET = 3

# ServerStatus.rejected[] index
REJECT_NOT_FINITE = 0
REJECT_MODE_RANGE = 1
REJECT_U_RANGE = 2
REJECT_FORCE_RANGE = 3
REJECT_UNKNOWN_RIG = 4
REJECT_STALE = 5
REJECT_OUT_OF_ORDER = 6
REJECT_BLOCKED = 7
REJECT_FAULT_RANGE = 8
REJECT_MAILBOX_FULL = 9
REJECT_LOCKSTEP = 10
REJECT_CAN_FRAME = 11
REJECT_SERVER_COMMAND = 12
REJECT_COUNT = 13


def constant_name(group, value):
    """The name of the constant of `group` ("VALVE", "MODE", "CAUSE", ...)
    with this value, e.g. constant_name("CAUSE", 2) == "CAUSE_LOAD_SEPARATION";
    None when there is none (COUNT entries are not names of a value)."""
    prefix = group.rstrip("_") + "_"
    for name, v in globals().items():
        if name.startswith(prefix) and not name.endswith("_COUNT") and v == value and isinstance(v, int):
            return name
    return None
