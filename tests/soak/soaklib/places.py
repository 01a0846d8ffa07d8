"""places.py - where pamhil-soak finds its programs and its DDS config: beside
itself, in the build tree, in the installed data directory, or on PATH."""
import collections
import os
import shutil

# script_dir: pamhil-soak's own directory; build_root, datadir and
# loopback_xml_source as meson configured them ('@...@' when unconfigured)
Places = collections.namedtuple("Places", "script_dir build_root datadir loopback_xml_source")


def find_program(places, name, args_path):
    if args_path:
        return args_path
    roots = [places.script_dir]
    env_build = os.environ.get("PAMHIL_BUILD_ROOT")
    for b in (env_build, places.build_root):
        if b and not b.startswith("@"):
            roots += [os.path.join(b, "server", "pamhild"), os.path.join(b, "server", "pamctl"),
                      os.path.join(b, "tests", "soak")]
    for r in roots:
        p = os.path.join(r, name)
        if os.path.isfile(p) and os.access(p, os.X_OK):
            return p
    return shutil.which(name)


def loopback_xml(places):
    cands = [os.path.join(places.script_dir, "..", "share", "pamhil", "cyclonedds-loopback.xml")]
    if not places.datadir.startswith("@"):
        cands.append(os.path.join(places.datadir, "cyclonedds-loopback.xml"))
    if not places.loopback_xml_source.startswith("@"):
        cands.append(places.loopback_xml_source)
    src = os.environ.get("PAMHIL_SOURCE_ROOT")
    if src:
        cands.append(os.path.join(src, "tests", "cyclonedds-loopback.xml"))
    for c in cands:
        if os.path.isfile(c):
            return os.path.abspath(c)
    return None
