"""pamhil - a controller's session of a pamhild server (pamhil HIL), in pure
Python on ctypes over the C library libpamhil-client (docs/python.md).

    import pamhil
    with pamhil.Client(domain=82, rig_id=3, security=None, timeout_s=5.0) as c:
        st = c.wait_server()                      # a pamhil.Status; raises pamhil.Error
        c.valve(pamhil.VALVE_PROPORTIONAL, 0.3)
        s = c.step(1)                             # lockstep: a pamhil.State
        print(s.t_sim_s, s.arm_position_m)

States, statuses, events, references and step replies are ctypes
Structures whose attributes have the IDL's names (idl/pamhil.idl); the
constants are the header's without the PAMHIL_ prefix. The library is
$PAMHIL_CLIENT_LIBRARY (a build tree's server/client/libpamhil-client.so),
else the installed libpamhil-client.so.0.
"""
from ._constants import *  # noqa: F401,F403  (VALVE_*, MODE_*, FAULT_*, ...)
from ._constants import constant_name
from ._errors import Error, LibraryNotFound
from ._types import Reference, SafetyEvent, State, Status, StepReply, Timing
from ._client import Client, version

__version__ = "0.1.0"

__all__ = ["Client", "Error", "LibraryNotFound", "State", "Status", "Timing", "SafetyEvent", "Reference",
           "StepReply", "version", "constant_name"] + \
    [n for n in dir() if n.isupper() and n.split("_")[0] in
     ("VALVE", "MODE", "FAULT", "SENSOR", "SAFETY", "CAUSE", "ACTION", "SERVER", "REJECT")]
