"""test_bench.py WHAT DOMAIN_BASE - pamhil-test run end to end on the example
cases (examples/cases/), judged from outside: its exit status, its JSON
report, its JUnit read by Debian's python3-junitparser (a consumer no one
here wrote), the recordings it leaves.

WHAT:
  examples  every example case meant to pass passes (-j 2), exit 0
  fails     the case meant to fail is FAIL with its expectation named, exit 1
  junit     the JUnit XML agrees with the JSON report (names, counts, messages)
  repro     the same lockstep cases twice (a sweep with random draws
            included): identical verdicts and recordings (t_mono_ns aside)
  shard     --shard 1/3 2/3 3/3 together run every case once; merge equals
            the unsharded report
  attach    `controller: {attach: true}`: a controller started beforehand (on
            the runner's domain, rig 1) is tested, and the runner starts none
"""
import csv
import glob
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import harness  # noqa: E402
from harness import check, finish  # noqa: E402

PAMHIL_TEST = os.path.join(harness.BUILD, "server", "pamhil-test", "pamhil-test")
CASES = os.path.join(harness.SOURCE, "examples", "cases")
FAILING = os.path.join(CASES, "bangbang-fails.yaml")


def passing_cases(lockstep_only=False):
    files = sorted(f for f in glob.glob(os.path.join(CASES, "*.yaml")) if f != FAILING)
    if lockstep_only:
        files = [f for f in files if "mode: sim" not in open(f).read()]
    return files


def run(args, out, timeout=1800):
    cmd = [PAMHIL_TEST] + args + ["--out", out]
    print("+ " + " ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    print(p.stdout, flush=True)
    return p


def report(path):
    with open(path) as f:
        return json.load(f)


def strip_times(rep):
    """A report with its wall-clock figures and paths taken out: what must
    agree between two runs of the same cases."""
    r = json.loads(json.dumps(rep))
    r["summary"].pop("wall_s", None)
    for c in r["cases"]:
        c.pop("wall_s", None)
        c.pop("artifacts", None)
    return r


def examples(base, tmp):
    js = os.path.join(tmp, "r.json")
    p = run(["run", "-j", "2", "--domain-base", str(base), "--json", js, "--plot"] + passing_cases(), tmp)
    check(p.returncode == 0, f"every example case passes (exit {p.returncode})")
    rep = report(js)
    s = rep["summary"]
    check(s["cases"] >= 10 and s["passed"] == s["cases"], f"{s['passed']} of {s['cases']} cases passed")
    for c in rep["cases"]:
        check(c["status"] == "pass", f"{c['suite']}/{c['name']}: {c['status']} {c.get('error') or ''}")
        png = (c.get("artifacts") or {}).get("plot")
        check(png is not None and os.path.getsize(png) > 1000, f"{c['name']}: plot {png}")
        rec = (c.get("artifacts") or {}).get("recording")
        check(rec is not None and os.path.getsize(rec) > 0, f"{c['name']}: recording {rec}")


def fails(base, tmp):
    js = os.path.join(tmp, "r.json")
    p = run(["run", "--domain-base", str(base), "--json", js, FAILING], tmp)
    check(p.returncode == 1, f"the failing case exits 1 (got {p.returncode})")
    rep = report(js)
    c = rep["cases"][0]
    check(c["status"] == "fail", f"status fail (got {c['status']})")
    failed = [e for e in c["expectations"] if e["status"] == "fail"]
    check(len(failed) == 1 and failed[0]["name"] == "tight-tracking",
          f"the failed expectation is named: {[e['name'] for e in failed]}")
    if failed:
        e = failed[0]
        check(e["measured"] is not None and e["bound"] is not None and e["measured"] > e["bound"],
              f"measured {e['measured']} beyond the bound {e['bound']}")
        check("FAIL" in p.stdout and "tight-tracking" in p.stdout, "the terminal names it")


def junit(base, tmp):
    from junitparser import JUnitXml, Failure, Error
    js, xml = os.path.join(tmp, "r.json"), os.path.join(tmp, "r.xml")
    files = passing_cases(lockstep_only=True)[:3] + [FAILING]
    p = run(["run", "-j", "2", "--domain-base", str(base), "--json", js, "--junit", xml] + files, tmp)
    check(p.returncode == 1, f"exit 1 with the failing case among them (got {p.returncode})")
    rep = report(js)
    doc = JUnitXml.fromfile(xml)
    suites = {}
    for suite in doc:
        for case in suite:
            suites.setdefault(suite.name, {})[case.name] = case
    want = {}
    for c in rep["cases"]:
        want.setdefault(c["suite"], {})[c["name"]] = c
    check(set(suites) == set(want), f"suites: JUnit {sorted(suites)} JSON {sorted(want)}")
    total = sum(len(v) for v in suites.values())
    check(total == rep["summary"]["cases"], f"{total} testcases = {rep['summary']['cases']} cases")
    check(doc.tests == rep["summary"]["cases"] and doc.failures == rep["summary"]["failed"]
          and doc.errors == rep["summary"]["errors"],
          f"totals tests {doc.tests} failures {doc.failures} errors {doc.errors} = JSON {rep['summary']}")
    for sname, cases in want.items():
        for cname, c in cases.items():
            jc = suites.get(sname, {}).get(cname)
            if not check(jc is not None, f"{sname}/{cname} in the JUnit file"):
                continue
            res = [r for r in jc.result if isinstance(r, (Failure, Error))]
            if c["status"] == "pass":
                check(not res, f"{cname}: no failure element")
            else:
                msgs = [e["message"] for e in c["expectations"] if e["status"] == "fail"]
                text = " ".join((r.message or "") + " " + (r.text or "") for r in res)
                check(res and all(m in text for m in msgs), f"{cname}: failure text carries {msgs}")


def recordings(out):
    """Every case's recording as it must repeat: t_mono_ns (the wall clock)
    dropped, and the controller's command seqs (its own numbering, which the
    examples start from the clock) as their changes from row to row, so that
    which period applied a new command still counts."""
    recs = {}
    for path in sorted(glob.glob(os.path.join(out, "*", "*", "recording.csv"))):
        with open(path) as f:
            rows = list(csv.reader(f))
        head = rows[0]
        mono = head.index("t_mono_ns")
        seqs = [head.index(c) for c in ("last_valve_seq", "last_operator_seq")]
        prev = rows[1]
        kept = []
        for r in rows[1:]:
            r2 = list(r)
            for i in seqs:
                r2[i] = str(int(r[i]) - int(prev[i]))
            prev = r
            kept.append(r2[:mono] + r2[mono + 1:])
        recs[os.path.relpath(path, out)] = kept
    return recs


def repro(base, tmp):
    files = passing_cases(lockstep_only=True)
    reps, recs = [], []
    for i in range(2):
        out = os.path.join(tmp, f"run{i}")
        js = os.path.join(tmp, f"r{i}.json")
        p = run(["run", "-j", "2", "--domain-base", str(base), "--json", js] + files, out)
        check(p.returncode == 0, f"run {i}: exit 0")
        reps.append(strip_times(report(js)))
        recs.append(recordings(out))
    check(reps[0] == reps[1], "identical verdicts (measured values to the last bit)")
    check(len(recs[0]) >= 5 and recs[0].keys() == recs[1].keys(), f"{len(recs[0])} recordings each")
    for k in recs[0]:
        check(recs[0][k] == recs[1].get(k), f"{k}: identical ({len(recs[0][k]) - 1} rows)")
    swept = [c["name"] for c in reps[0]["cases"] if "[" in c["name"]]
    check(len(swept) >= 4, f"sweep draws among them: {swept[:3]}...")


def shard(base, tmp):
    files = passing_cases(lockstep_only=True)
    lists = []
    for k in (1, 2, 3):
        p = subprocess.run([PAMHIL_TEST, "run", "--list", "--shard", f"{k}/3"] + files[::-1],
                           stdout=subprocess.PIPE, text=True)
        lists.append(p.stdout.split())
    allc = subprocess.run([PAMHIL_TEST, "run", "--list"] + files, stdout=subprocess.PIPE, text=True).stdout.split()
    union = sorted(sum(lists, []))
    check(union == sorted(allc) and len(set(union)) == len(union),
          f"shards {[len(x) for x in lists]} = {len(allc)} cases, each once")
    whole = os.path.join(tmp, "whole.json")
    p = run(["run", "-j", "2", "--domain-base", str(base), "--json", whole] + files, os.path.join(tmp, "w"))
    check(p.returncode == 0, "the unsharded run passes")
    parts = []
    for k in (1, 2, 3):
        js = os.path.join(tmp, f"s{k}.json")
        p = run(["run", "-j", "2", "--domain-base", str(base), "--shard", f"{k}/3", "--json", js] + files,
                os.path.join(tmp, f"s{k}"))
        check(p.returncode == 0, f"shard {k}/3 passes")
        parts.append(js)
    merged, mxml = os.path.join(tmp, "merged.json"), os.path.join(tmp, "merged.xml")
    p = subprocess.run([PAMHIL_TEST, "merge", "--json", merged, "--junit", mxml] + parts)
    check(p.returncode == 0, "merge exits 0")
    check(strip_times(report(merged)) == strip_times(report(whole)), "merged = unsharded (times aside)")
    from junitparser import JUnitXml
    check(JUnitXml.fromfile(mxml).tests == len(allc), "the merged JUnit has every case")


ATTACH_CASE = """suite: attach
name: step
duration: 3
server: {mode: lockstep, rate: 1000}
controller: {attach: true}
reference:
  - {at: 0, hold: 0.6}
expect:
  - settle: {value: 0.6, tolerance: 0.01, by: 2}
  - no_trip: {}
"""


def attach(base, tmp):
    case = os.path.join(tmp, "attach.yaml")
    with open(case, "w") as f:
        f.write(ATTACH_CASE)
    pid = os.path.join(harness.BUILD, "examples", "pamhil-pid")
    # set point 0.2 m: it follows the case's Reference (0.6 m) once the runner's pamhild is up
    ctl = subprocess.Popen([pid, "0.2", "--domain", str(base), "--duration", "3", "--timeout", "120", "--json"],
                           stdout=subprocess.PIPE, text=True)
    js = os.path.join(tmp, "r.json")
    p = run(["run", "--domain-base", str(base), "--json", js, case], tmp)
    out, _ = ctl.communicate(timeout=120)
    print(out, flush=True)
    check(p.returncode == 0, f"the attached controller's case passes (exit {p.returncode})")
    c = report(js)["cases"][0]
    check(c["status"] == "pass" and c["artifacts"]["controller_log"] in (None, ""),
          f"status {c['status']}, no controller started by the runner ({c['artifacts']['controller_log']})")
    check(ctl.returncode == 0 and json.loads(out)["steps"] > 0, f"the controller stepped the plant (exit {ctl.returncode})")


def main():
    what, base = sys.argv[1], int(sys.argv[2])
    with tempfile.TemporaryDirectory(prefix="pamhil-bench-") as tmp:
        {"examples": examples, "fails": fails, "junit": junit, "repro": repro, "shard": shard,
         "attach": attach}[what](base, tmp)
    finish()


if __name__ == "__main__":
    main()
