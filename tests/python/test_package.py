"""test_package.py - the pamhil package without a server: its ctypes
Structures laid out as the C structs of <pamhil/client.h> (a C program made
from the Structures' field lists prints sizeof and offsetof of every field,
compiled against the header), its constants equal to the header's, the
options checked, a clear pamhil.Error when no server answers or the library
is missing.

usage: /usr/bin/python3 tests/python/test_package.py DOMAIN   (meson test python_package)
env: PAMHIL_SOURCE_ROOT, PAMHIL_CLIENT_LIBRARY, PYTHONPATH (the build tree's python/), CC
"""
import ctypes
import ctypes.util
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest

import pamhil
from pamhil import _types

SOURCE = os.environ.get("PAMHIL_SOURCE_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
HEADER_DIR = os.path.join(SOURCE, "server", "client")
HEADER = os.path.join(HEADER_DIR, "pamhil", "client.h")
DOMAIN = int(sys.argv.pop(1)) if len(sys.argv) > 1 and sys.argv[1].isdigit() else 110

# the Python Structure and its C struct
STRUCTS = [
    (_types.Options, "pamhil_client_options"),
    (pamhil.State, "pamhil_state"),
    (pamhil.Timing, "pamhil_timing"),
    (pamhil.Status, "pamhil_status"),
    (pamhil.SafetyEvent, "pamhil_safety_event"),
    (pamhil.Reference, "pamhil_reference"),
    (pamhil.StepReply, "pamhil_step_reply"),
]


def header_text():
    with open(HEADER) as f:
        return f.read()


def c_layout():
    """{(struct, field): (offset, size)} and {(struct, None): (sizeof, alignof)} from the C compiler"""
    lines = ["#include <stdio.h>", "#include <stddef.h>", "#include <stdalign.h>", "#include <pamhil/client.h>",
             "int main(void)", "{"]
    for cls, cname in STRUCTS:
        lines.append(f'\tprintf("{cname} - %zu %zu\\n", sizeof(struct {cname}), alignof(struct {cname}));')
        for fname, _ in cls._fields_:
            lines.append(f'\tprintf("{cname} {fname} %zu %zu\\n", offsetof(struct {cname}, {fname}), '
                         f'sizeof(((struct {cname} *)0)->{fname}));')
    lines += ["\treturn 0;", "}"]
    with tempfile.TemporaryDirectory() as d:
        src, exe = os.path.join(d, "layout.c"), os.path.join(d, "layout")
        with open(src, "w") as f:
            f.write("\n".join(lines) + "\n")
        cc = os.environ.get("CC", "cc")
        subprocess.run([cc, "-std=gnu17", "-Wall", "-Werror", "-I", HEADER_DIR, src, "-o", exe], check=True)
        out = subprocess.run([exe], check=True, capture_output=True, text=True).stdout
    layout = {}
    for line in out.splitlines():
        cname, fname, a, b = line.split()
        layout[(cname, None if fname == "-" else fname)] = (int(a), int(b))
    return layout


class Layout(unittest.TestCase):
    """every Structure matches its C struct: each field's offset and size, the
    struct's size and alignment (so no C field is missing either: the fields
    tile the struct as in C)"""

    @classmethod
    def setUpClass(cls):
        cls.c = c_layout()

    def test_structs(self):
        for cls, cname in STRUCTS:
            with self.subTest(struct=cname):
                self.assertEqual(self.c[(cname, None)], (ctypes.sizeof(cls), ctypes.alignment(cls)),
                                 f"struct {cname}: (sizeof, alignof) C vs Python")
                for fname, _ in cls._fields_:
                    d = getattr(cls, fname)
                    self.assertEqual(self.c[(cname, fname)], (d.offset, d.size), f"{cname}.{fname}: offset, size")

    def test_every_c_field(self):
        """the header's field names in each struct, in order, are the Structure's"""
        text = header_text()
        for cls, cname in STRUCTS:
            body = re.search(r"struct %s \{(.*?)\n\};" % cname, text, re.S).group(1)
            body = re.sub(r"/\*.*?\*/", "", body, flags=re.S)
            names = re.findall(r"(\w+)(?:\[[^\]]*\])?;", body)
            with self.subTest(struct=cname):
                self.assertEqual(names, [n for n, _ in cls._fields_])


class Constants(unittest.TestCase):
    def test_every_header_constant(self):
        text = header_text()
        found = re.findall(r"^#define PAMHIL_([A-Z0-9_]+)\s+(-?\d+)\b", text, re.M)
        wire = [(n, int(v)) for n, v in found if not n.startswith("CLIENT_VERSION")]
        self.assertGreater(len(wire), 50)
        for name, value in wire:
            with self.subTest(name=name):
                self.assertEqual(getattr(pamhil, name, None), value, f"pamhil.{name} vs PAMHIL_{name}")
        mine = {n for n in pamhil.__all__ if n.isupper()}
        self.assertEqual(mine, {n for n, _ in wire}, "pamhil's constants are exactly the header's")

    def test_every_function(self):
        """every function of the header has its prototype in the package (and no other)"""
        from pamhil import _lib
        declared = set(re.findall(r"\b(pamhil_client_\w+)\s*\(", re.sub(r"/\*.*?\*/", "", header_text(), flags=re.S)))
        declared -= {"pamhil_client_options"}
        self.assertEqual(declared, set(_lib._PROTOTYPES))

    def test_names(self):
        self.assertEqual(pamhil.constant_name("CAUSE", pamhil.CAUSE_WATCHDOG), "CAUSE_WATCHDOG")
        self.assertEqual(pamhil.constant_name("VALVE", 3), "VALVE_PROPORTIONAL")
        self.assertIsNone(pamhil.constant_name("CAUSE", 99))

    def test_version(self):
        v = pamhil.version()
        text = header_text()
        parts = [re.search(r"#define PAMHIL_CLIENT_VERSION_%s (\d+)" % p, text).group(1)
                 for p in ("MAJOR", "MINOR", "PATCH")]
        self.assertEqual(v, ".".join(parts))


class Options(unittest.TestCase):
    """bad option types are TypeError / ValueError naming the option; bounds
    are the library's (a pamhil.Error naming the field and the bound)"""

    def test_types(self):
        for kw in ({"domain": "82"}, {"domain": 1.5}, {"rig_id": None}, {"domain": True}, {"timeout_s": "5"},
                   {"security": 7}):
            with self.subTest(**{k: repr(v) for k, v in kw.items()}):
                with self.assertRaises(TypeError) as e:
                    pamhil.Client(**kw)
                self.assertIn(next(iter(kw)), str(e.exception))

    def test_values(self):
        for kw in ({"domain": -1}, {"rig_id": 2**32}, {"timeout_s": 0.0}, {"timeout_s": float("nan")},
                   {"timeout_s": -1}, {"security": "a\0b"}):
            with self.subTest(**{k: repr(v) for k, v in kw.items()}):
                with self.assertRaises(ValueError) as e:
                    pamhil.Client(**kw)
                self.assertIn(next(iter(kw)), str(e.exception))

    def test_library_bounds(self):
        """out of the library's bounds: its one line, naming the field"""
        for kw, word in (({"domain": 100000}, "domain"), ({"domain": DOMAIN, "rig_id": 70000}, "rig")):
            with self.subTest(**kw):
                try:
                    with pamhil.Client(timeout_s=0.5, **kw) as c:
                        c.wait_server(0.2)
                    self.fail(f"{kw}: no error")
                except pamhil.Error as e:
                    msg = str(e)
                    print(f"  {kw}: {msg}")
                    self.assertIn(word, msg)
                    self.assertNotIn("\n", msg)

    def test_security_missing(self):
        with self.assertRaises(pamhil.Error) as e:
            pamhil.Client(domain=DOMAIN, security="/nonexistent/dir/ctl")
        print(f"  security: {e.exception}")
        self.assertTrue(str(e.exception))
        self.assertNotIn("\n", str(e.exception))

    def test_call_arguments(self):
        with pamhil.Client(domain=DOMAIN, timeout_s=0.5) as c:
            with self.assertRaises(TypeError):
                c.valve("fill")
            with self.assertRaises(TypeError):
                c.valve(pamhil.VALVE_PROPORTIONAL, "0.3")
            with self.assertRaises(ValueError):
                c.step(0)
            with self.assertRaises(ValueError):
                c.step_with(pamhil.VALVE_HOLD, 0.0, -1)
            with self.assertRaises(TypeError):
                c.disturb(pamhil.FAULT_LOAD_CHANGE, value="heavy")
            with self.assertRaises(ValueError):
                c.latest(timeout_s=0)


class NoServer(unittest.TestCase):
    def test_wait_server(self):
        """no pamhild on the domain: wait_server raises pamhil.Error, one line"""
        with pamhil.Client(domain=DOMAIN, rig_id=3, timeout_s=5.0) as c:
            t0 = time.monotonic()
            with self.assertRaises(pamhil.Error) as e:
                c.wait_server(timeout_s=0.5)
            waited = time.monotonic() - t0
            msg = str(e.exception)
            print(f"  wait_server: {msg} (after {waited:.2f} s)")
            self.assertTrue(msg)
            self.assertNotIn("\n", msg)
            self.assertEqual(c.error, msg)
            self.assertIsNone(c.mode)
            self.assertIsNone(c.last_event())

    def test_calls_without_server(self):
        """the calls that need the server fail with an Error, never hang past their timeout"""
        with pamhil.Client(domain=DOMAIN, timeout_s=0.3) as c:
            for name, call in (("step", lambda: c.step(1)), ("latest", lambda: c.latest(0.2)),
                               ("status", lambda: c.status(0.2)),
                               ("disturb", lambda: c.disturb(pamhil.FAULT_LOAD_CHANGE, -1.0, 30.0)),
                               ("reset_plant", c.reset_plant)):
                with self.subTest(call=name):
                    with self.assertRaises(pamhil.Error) as e:
                        call()
                    print(f"  {name}: {e.exception}")
                    self.assertNotIn("\n", str(e.exception))

    def test_closed(self):
        c = pamhil.Client(domain=DOMAIN, timeout_s=0.3)
        c.close()
        c.close()
        for call in (lambda: c.step(1), lambda: c.step_with(pamhil.VALVE_HOLD), lambda: c.valve(1), c.wait_server):
            with self.assertRaises(pamhil.Error):
                call()


class Example(unittest.TestCase):
    """examples/python/pid.py's command line: exit 2 and one line naming the
    option and its bound; no server: exit 1 and one line"""

    PID = os.path.join(SOURCE, "examples", "python", "pid.py")

    def run_pid(self, *args):
        return subprocess.run([sys.executable, self.PID] + list(args), capture_output=True, text=True, timeout=60)

    def test_usage(self):
        for args, word in ((["2.5"], "SETPOINT_M"), (["0.5", "--rate", "50"], "--rate"), ([], "SETPOINT_M"),
                           (["0.5", "--kp", "x"], "--kp"), (["0.5", "--domain", "1.5"], "--domain"),
                           (["0.5", "--bogus"], "--bogus"), (["0.5", "--security", ""], "--security")):
            with self.subTest(args=args):
                p = self.run_pid(*args)
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn(word, p.stderr)

    def test_no_server(self):
        p = self.run_pid("0.5", "--domain", str(DOMAIN), "--timeout", "0.5")
        print(f"  pid.py: {p.stderr.strip()}")
        self.assertEqual(p.returncode, 1)
        self.assertEqual(len(p.stderr.strip().splitlines()), 1)
        self.assertTrue(p.stderr.startswith("pid.py: "))


class Library(unittest.TestCase):
    def _import_with(self, env):
        e = dict(os.environ)
        e.update(env)
        code = "import pamhil\ntry:\n    pamhil.Client()\nexcept pamhil.LibraryNotFound as e:\n    print('NF', e)\n"
        return subprocess.run([sys.executable, "-c", code], env=e, capture_output=True, text=True, timeout=60)

    def test_missing(self):
        p = self._import_with({"PAMHIL_CLIENT_LIBRARY": "/nonexistent/libpamhil-client.so"})
        print("  " + p.stdout.strip())
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertTrue(p.stdout.startswith("NF "))
        self.assertIn("PAMHIL_CLIENT_LIBRARY", p.stdout)
        self.assertIn("/nonexistent/libpamhil-client.so", p.stdout)

    def test_not_the_library(self):
        p = self._import_with({"PAMHIL_CLIENT_LIBRARY": ctypes.util.find_library("m") or "libm.so.6"})
        print("  " + p.stdout.strip())
        self.assertIn("not libpamhil-client", p.stdout)

    def test_records(self):
        s = pamhil.State(seq=5, arm_position_m=0.25)
        self.assertEqual(s.as_dict()["arm_position_m"], 0.25)
        self.assertEqual(s, pamhil.State(seq=5, arm_position_m=0.25))
        self.assertNotEqual(s, pamhil.State(seq=6, arm_position_m=0.25))
        st = pamhil.Status()
        st.command_reason = b"record_dir not set"
        d = st.as_dict()
        self.assertEqual(d["command_reason"], "record_dir not set")
        self.assertEqual(len(d["rejected"]), pamhil.REJECT_COUNT)
        self.assertEqual(set(d["wake_latency"]), {"min_us", "mean_us", "p50_us", "p99_us", "max_us"})
        self.assertIn("arm_position_m=0.25", repr(s))


if __name__ == "__main__":
    unittest.main(verbosity=2)
