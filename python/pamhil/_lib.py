"""Finding and loading libpamhil-client, and the C prototypes.

The library is the file $PAMHIL_CLIENT_LIBRARY names (a build tree's
server/client/libpamhil-client.so), else the installed one by its soname,
else the one in the libdir `meson install` put it in (_install.py).
"""
import ctypes
import ctypes.util
import os

from . import _types as t
from ._errors import LibraryNotFound

SONAME = "libpamhil-client.so.0"
ENV = "PAMHIL_CLIENT_LIBRARY"

_lib = None


def _candidates():
    path = os.environ.get(ENV)
    if path:
        return [path], True
    found = ctypes.util.find_library("pamhil-client")
    names = [SONAME]
    if found and found != SONAME:
        names.append(found)
    try:  # the install's own libdir (absent in the source tree)
        from ._install import LIBDIR
        names.append(os.path.join(LIBDIR, SONAME))
    except ImportError:
        pass
    return names, False


P = ctypes.POINTER
c_client_p = ctypes.c_void_p

# ctx, state, reference (NULL: none), *mode, *u, *periods -> 0: go on
LOCKSTEP_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, P(t.State), P(t.Reference),
                               P(ctypes.c_int32), P(ctypes.c_double), P(ctypes.c_uint32))
SAFETY_EVENT_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, P(t.SafetyEvent))
# ctx, topic (PAMHIL_CLIENT_TOPIC_*), the topic's public struct
SAMPLE_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p)

_PROTOTYPES = {
    "pamhil_client_version": (ctypes.c_char_p, []),
    "pamhil_client_open": (c_client_p, [P(t.Options), ctypes.c_char_p, ctypes.c_size_t]),
    "pamhil_client_close": (None, [c_client_p]),
    "pamhil_client_error": (ctypes.c_char_p, [c_client_p]),
    "pamhil_client_wait_server": (ctypes.c_int, [c_client_p, ctypes.c_double, P(t.Status)]),
    "pamhil_client_status": (ctypes.c_int, [c_client_p, ctypes.c_double, P(t.Status)]),
    "pamhil_client_status_after": (ctypes.c_int, [c_client_p, ctypes.c_uint64, ctypes.c_double, P(t.Status)]),
    "pamhil_client_mode": (ctypes.c_int, [c_client_p]),
    "pamhil_client_valve": (ctypes.c_int, [c_client_p, ctypes.c_int32, ctypes.c_double]),
    "pamhil_client_operator_force": (ctypes.c_int, [c_client_p, ctypes.c_double]),
    "pamhil_client_step": (ctypes.c_int, [c_client_p, ctypes.c_uint32, P(t.State)]),
    "pamhil_client_step_reply": (ctypes.c_int, [c_client_p, ctypes.c_uint32, P(t.State), P(t.StepReply)]),
    "pamhil_client_step_with": (ctypes.c_int, [c_client_p, ctypes.c_int32, ctypes.c_double, ctypes.c_uint32,
                                               P(t.State), P(t.StepReply)]),
    "pamhil_client_run_lockstep": (ctypes.c_int, [c_client_p, ctypes.c_uint32, LOCKSTEP_FN, ctypes.c_void_p]),
    "pamhil_client_latest": (ctypes.c_int, [c_client_p, ctypes.c_double, P(t.State)]),
    "pamhil_client_reference": (ctypes.c_int, [c_client_p, P(t.Reference)]),
    "pamhil_client_disturb": (ctypes.c_int, [c_client_p, ctypes.c_int32, ctypes.c_double, ctypes.c_double,
                                             ctypes.c_int32]),
    "pamhil_client_server_command": (ctypes.c_int, [c_client_p, ctypes.c_int32, ctypes.c_char_p, ctypes.c_double,
                                                    P(t.Status)]),
    "pamhil_client_reset_plant": (ctypes.c_int, [c_client_p]),
    "pamhil_client_safety_reset": (ctypes.c_int, [c_client_p]),
    "pamhil_client_flush": (ctypes.c_int, [c_client_p, ctypes.c_double]),
    "pamhil_client_subscribe": (ctypes.c_int, [c_client_p, ctypes.c_int, SAMPLE_FN, ctypes.c_void_p]),
    "pamhil_client_resends": (ctypes.c_uint64, [c_client_p]),
    "pamhil_client_last_event": (ctypes.c_int, [c_client_p, P(t.SafetyEvent)]),
    "pamhil_client_on_safety_event": (ctypes.c_int, [c_client_p, SAFETY_EVENT_FN, ctypes.c_void_p]),
}


# added to the 0.1 API later: a library without them is still libpamhil-client
_LATER = {"pamhil_client_resends", "pamhil_client_status_after", "pamhil_client_step_reply",
          "pamhil_client_flush", "pamhil_client_subscribe"}


def load():
    """The loaded library, with its prototypes set (loaded once).
    Raises LibraryNotFound naming what was tried."""
    global _lib
    if _lib is not None:
        return _lib
    names, from_env = _candidates()
    errors = []
    for name in names:
        try:
            lib = ctypes.CDLL(name)
        except OSError as e:
            errors.append(str(e))
            continue
        missing = [f for f in _PROTOTYPES if f not in _LATER and not hasattr(lib, f)]
        if missing:
            more = f" and {len(missing) - 3} more" if len(missing) > 3 else ""
            errors.append(f"{name}: not libpamhil-client (no {', '.join(missing[:3])}{more})")
            continue
        for fname, (res, args) in _PROTOTYPES.items():
            if not hasattr(lib, fname):
                continue
            fn = getattr(lib, fname)
            fn.restype = res
            fn.argtypes = args
        _lib = lib
        return lib
    where = f"${ENV} = {names[0]}" if from_env else \
        f"{SONAME} (installed; or set ${ENV} to the built library, e.g. build/server/client/libpamhil-client.so)"
    raise LibraryNotFound(f"libpamhil-client not loaded from {where}: {'; '.join(errors)}")
