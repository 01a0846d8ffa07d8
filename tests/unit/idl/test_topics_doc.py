#!/usr/bin/python3
"""test_topics_doc.py - docs/topics.md against the contract's one table of
types and names (idl/pamhil_types.h, printed by print_tables):

- the section between the markers `<!-- generated: print_tables -->` and
  `<!-- end generated -->` is print_tables' output to the byte;
- every hand-written field table ("## <Type> ..." sections) lists exactly
  the IDL type's fields;
- the rejected-input causes table has the REJECT_* names at their indexes.

    test_topics_doc.py PRINT_TABLES DOCS/topics.md [--write]

--write rewrites the generated section from print_tables."""
import os
import re
import subprocess
import sys

BEGIN, END = "<!-- generated: print_tables -->\n", "<!-- end generated -->\n"


def tables(md):
    """{type name: [(section title, set of field names)]} of the hand tables"""
    out = {}
    title = None
    for line in md.split("\n"):
        m = re.match(r"## (\w+)", line)
        if m:
            title = m.group(1)
            continue
        if line.startswith("#### ") or line.startswith("### "):
            title = None if line.startswith("#### ") else title
        if title and line.startswith("| `"):
            first = line.split("|")[1]
            names = re.findall(r"`(\w+)(?:\[\d+\])?`", first)
            out.setdefault(title, set()).update(names)
    return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    printer, path = sys.argv[1], sys.argv[2]
    gen = subprocess.run([printer], check=True, capture_output=True, text=True).stdout
    with open(path, encoding="utf-8") as f:
        md = f.read()
    if BEGIN not in md or END not in md:
        sys.exit(f"FAIL  {path}: no {BEGIN.strip()} ... {END.strip()} section")
    head, rest = md.split(BEGIN, 1)
    body, tail = rest.split(END, 1)
    if "--write" in sys.argv:
        with open(path, "w", encoding="utf-8") as f:
            f.write(head + BEGIN + gen + END + tail)
        print(f"wrote {path}")
        return
    failed = 0
    if body != gen:
        failed += 1
        print(f"FAIL  {path}: the generated section differs from print_tables "
              f"(run /usr/bin/python3 {os.path.abspath(sys.argv[0])} {os.path.abspath(printer)} {path} --write)")
    else:
        print("ok    the generated field and name tables are the contract's")
    # the fields of each type from the generated tables
    fields, names = {}, {}
    for block in re.split(r"^#### ", gen, flags=re.M)[1:]:
        title, *rows = block.split("\n")
        cells = [r.split("|") for r in rows if r.startswith("| `") or re.match(r"\| -?\d", r)]
        if title.endswith("_*"):
            names[title[:-2]] = [(int(c[1]), c[3].strip().strip("`")) for c in cells]
        else:
            fields[title] = {re.match(r" `(\w+)`", c[1]).group(1) for c in cells}
    hand = tables(head + tail)
    for t, want in fields.items():
        if t not in hand:
            continue
        got = hand[t]
        if t in ("StepRequest", "StepReply"):
            continue
        if got != want:
            failed += 1
            print(f"FAIL  {path}: ## {t}: the table lists {sorted(got - want)} not in the IDL, "
                  f"misses {sorted(want - got)}")
        else:
            print(f"ok    ## {t}: the table lists every field of the IDL's {t}")
    # Lockstep: StepRequest's table; StepReply's fields are in the prose after it
    step = hand.get("Lockstep", set())
    both = fields["StepRequest"] | fields["StepReply"]
    if not fields["StepRequest"] <= step <= both:
        failed += 1
        print(f"FAIL  {path}: ## Lockstep: lists {sorted(step - both)} not in the IDL, "
              f"misses {sorted(fields['StepRequest'] - step)} of StepRequest")
    else:
        print("ok    ## Lockstep: the StepRequest table lists every field of the IDL's")
    rows = re.findall(r"^\| (\d+) \| `(\w+)` \|", head.split("### Rejected-input causes")[1].split("\n\n")[1],
                      flags=re.M) if "### Rejected-input causes" in head else []
    if [(int(i), n) for i, n in rows] != names["REJECT"]:
        failed += 1
        print(f"FAIL  {path}: the rejected-input causes table is not REJECT_* {names['REJECT']}: {rows}")
    else:
        print("ok    the rejected-input causes are the REJECT_* names at their indexes")
    print(f"{'FAILED' if failed else 'passed'}: {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
