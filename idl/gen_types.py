#!/usr/bin/python3
"""gen_types.py - the one description of every type and enumeration of
idl/pamhil.idl, as C tables (idl/pamhil_types.h is their API).

    gen_types.py types  pamhil.idl OUT.c    # field and enum tables (idl/)
    gen_types.py safety pamhil.idl OUT.c    # safety/'s cause and state names

It reads the subset of IDL the file uses: one module, `const long NAME = N;`,
structs with @key members, the member types below, arrays `T name[N]`,
`string<N>`, a nested struct, trailing `//` comments (continued on the next
line when that line is a comment alone in the same column). A member's
comment that starts with `PREFIX_*` makes it an enumerated field of that
prefix's constants; `PREFIX_* bits` and `(1 << PREFIX_*)` a bit set of them;
`by PREFIX_* cause` on an array an array indexed by them. An enumeration is
the constants that share a prefix (the text before the first `_`), less the
`*_COUNT` ones; its wire name is the rest of the constant's name in lower
case (CAUSE_LOAD_SEPARATION -> load_separation).
"""
import re
import sys

KINDS = {
    "unsigned long": "U32",
    "long": "I32",
    "unsigned long long": "U64",
    "long long": "I64",
    "double": "F64",
    "boolean": "BOOL",
}

# the unit a member's name ends with (SI inside; MPa at the edge)
UNITS = [
    ("_MPa_gauge", "MPa gauge"), ("_MPa", "MPa"), ("_m_s2", "m/s^2"), ("_m_s", "m/s"),
    ("_ns", "ns"), ("_us", "us"), ("_hz", "Hz"), ("_kg", "kg"), ("_N", "N"),
    ("_m", "m"), ("_s", "s"),
]


class Idl:
    def __init__(self):
        self.consts = []   # (name, value, comment)
        self.structs = []  # (name, [member dict])


def strip_comment(line):
    i = line.find("//")
    return (line, None, -1) if i < 0 else (line[:i], line[i + 2:].strip(), i)


def parse(path):
    idl = Idl()
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    cur = None        # the struct being read
    last = None       # the item the previous line's comment belongs to
    last_col = -1
    block = []        # the comment lines just above this line
    for n, raw in enumerate(lines, 1):
        code, comment, col = strip_comment(raw)
        code = code.strip()
        if not code:
            if comment is not None and last is not None and col == last_col:
                last["comment"] += " " + comment
            else:
                last = None
                block = block + [comment] if comment is not None else []
            continue
        last = None
        above, block = " ".join(block), []
        m = re.fullmatch(r"module\s+(\w+)\s*\{", code)
        if m:
            continue
        m = re.fullmatch(r"const\s+long\s+(\w+)\s*=\s*(-?\d+)\s*;", code)
        if m:
            item = {"name": m.group(1), "value": int(m.group(2)), "comment": comment or ""}
            idl.consts.append(item)
            last, last_col = (item, col) if comment is not None else (None, -1)
            continue
        m = re.fullmatch(r"struct\s+(\w+)\s*\{", code)
        if m:
            cur = (m.group(1), [], above)
            idl.structs.append(cur)
            continue
        if code in ("};",):
            cur = None
            continue
        m = re.fullmatch(r"(@key\s+)?(unsigned long long|unsigned long|long long|long|double|boolean|"
                         r"string<(\d+)>|\w+)\s+(\w+)(\[(\d+)\])?\s*;", code)
        if m and cur is not None:
            t = m.group(2)
            item = {"name": m.group(4), "key": m.group(1) is not None, "comment": comment or "",
                    "count": int(m.group(6)) if m.group(6) else 1}
            if t in KINDS:
                item["kind"] = KINDS[t]
            elif m.group(3):
                item["kind"], item["bound"] = "STRING", int(m.group(3))
            else:
                item["kind"], item["struct"] = "STRUCT", t
            cur[1].append(item)
            last, last_col = (item, col) if comment is not None else (None, -1)
            continue
        sys.exit(f"{path}:{n}: gen_types.py cannot read this line: {raw.strip()}")
    return idl


def enums(idl):
    out = {}
    for c in idl.consts:
        prefix, rest = c["name"].split("_", 1)
        if c["name"].endswith("_COUNT"):
            continue
        out.setdefault(prefix, []).append((c["name"], rest.lower(), c["value"], c["comment"]))
    return out


def enum_use(comment, prefixes):
    """(prefix, use) of a member's comment, or (None, None)"""
    for p in prefixes:
        if re.search(r"\(1 << " + p + r"_\*\)", comment) or re.match(p + r"_\* bits", comment):
            return p, "BITS"
        if re.search(r"by " + p + r"_\* cause", comment):
            return p, "INDEX"
        if re.match(p + r"_\*", comment):
            return p, "VALUE"
    return None, None


def unit_of(name):
    for suffix, unit in UNITS:
        if name.endswith(suffix):
            return unit
    return ""


def c_string(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def gen_types(idl, out):
    en = enums(idl)
    w = out.write
    w("/* generated by idl/gen_types.py from idl/pamhil.idl: do not edit */\n")
    w("#include <stddef.h>\n\n#include \"pamhil_types.h\"\n\n")
    for p, vals in en.items():
        w(f"static const struct pamhil_enum_value enum_{p}_values[] = {{\n")
        for name, wire, value, comment in vals:
            w(f"\t{{{c_string(name)}, {c_string(wire)}, {value}, {c_string(comment)}}},\n")
        w("};\n")
        w(f"const struct pamhil_enum pamhil_enum_{p} = {{{c_string(p)}, enum_{p}_values, {len(vals)}}};\n\n")
    w("const struct pamhil_enum *const pamhil_enums[] = {\n")
    for p in en:
        w(f"\t&pamhil_enum_{p},\n")
    w("};\nconst unsigned pamhil_enum_count = sizeof pamhil_enums / sizeof pamhil_enums[0];\n\n")
    names = [s[0] for s in idl.structs]
    for name, _, _ in idl.structs:
        w(f"extern const struct pamhil_type pamhil_type_{name};\n")
    w("\n")
    for name, members, desc in idl.structs:
        ct = f"pamhil_{name}"
        w(f"static const struct pamhil_field fields_{name}[] = {{\n")
        for m in members:
            p, use = enum_use(m["comment"], en)
            sub = f"&pamhil_type_{m['struct']}" if m["kind"] == "STRUCT" else "NULL"
            if m["kind"] == "STRUCT" and m["struct"] not in names:
                sys.exit(f"gen_types.py: {name}.{m['name']}: unknown type {m['struct']}")
            w(f"\t{{{c_string(m['name'])}, PAMHIL_KIND_{m['kind']}, offsetof({ct}, {m['name']}), "
              f"sizeof((({ct} *)0)->{m['name']}), {m['count']}, {'true' if m['key'] else 'false'}, "
              f"{c_string(unit_of(m['name']))}, {c_string(m['comment'])}, "
              f"{'&pamhil_enum_' + p if p else 'NULL'}, PAMHIL_ENUM_{use or 'NONE'}, {sub}}},\n")
        w("};\n")
        w(f"const struct pamhil_type pamhil_type_{name} = {{{c_string(name)}, {c_string('pamhil::' + name)}, "
          f"sizeof({ct}), fields_{name}, {len(members)}, {c_string(desc)}}};\n\n")
    w("const struct pamhil_type *const pamhil_types[] = {\n")
    for name in names:
        w(f"\t&pamhil_type_{name},\n")
    w("};\nconst unsigned pamhil_type_count = sizeof pamhil_types / sizeof pamhil_types[0];\n")


def gen_safety(idl, out):
    """safety/ uses no other module: its names are generated into it from the
    same IDL (tests/unit/safety checks its enums' numbers against the IDL's)"""
    en = enums(idl)
    w = out.write
    w("/* RT-SAFE */\n/* generated by idl/gen_types.py from idl/pamhil.idl: do not edit */\n")
    w("#include <string.h>\n\n#include \"pam_safety.h\"\n\n")
    for p, ctype, fn, count in (("CAUSE", "enum pam_trip_cause", "pam_trip_cause_name", "PAM_CAUSE_COUNT"),
                                ("SAFETY", "enum pam_safety_state", "pam_safety_state_name", None)):
        vals = en[p]
        w(f"static const char *const {p.lower()}_names[] = {{\n")
        for i, (name, wire, value, _) in enumerate(vals):
            if value != i:
                sys.exit(f"gen_types.py: {name} = {value}: safety names need 0, 1, 2, ...")
            w(f"\t{c_string(wire)},\n")
        w("};\n\n")
        w(f"const char *{fn}({ctype} v)\n{{\n")
        w(f"\treturn (unsigned)v < sizeof {p.lower()}_names / sizeof {p.lower()}_names[0] ? "
          f"{p.lower()}_names[v] : \"unknown\";\n}}\n\n")
    w("enum pam_trip_cause pam_trip_cause_from_name(const char *name)\n{\n")
    w("\tfor (unsigned c = 0; name != NULL && c < sizeof cause_names / sizeof cause_names[0]; c++)\n")
    w("\t\tif (strcmp(name, cause_names[c]) == 0)\n\t\t\treturn (enum pam_trip_cause)c;\n")
    w("\treturn PAM_CAUSE_COUNT;\n}\n")


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in ("types", "safety"):
        sys.exit(__doc__)
    idl = parse(sys.argv[2])
    with open(sys.argv[3], "w", encoding="utf-8") as out:
        (gen_types if sys.argv[1] == "types" else gen_safety)(idl, out)


if __name__ == "__main__":
    main()
