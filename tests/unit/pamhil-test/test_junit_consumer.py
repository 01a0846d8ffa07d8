#!/usr/bin/env python3
"""test_junit_consumer.py - pamhil-test's JUnit XML as a CI consumer reads
it: report_selftest writes the same synthetic results as JSON and JUnit;
junitparser (Debian's python3-junitparser) must find in the XML every
suite in the order of first appearance, every case with its class name,
name and time, the totals, and for each failed or error case the message
and text the JSON implies (XML-escaped text coming back unchanged, what XML
1.0 cannot carry as U+FFFD).

    test_junit_consumer.py PATH/TO/report_selftest
"""
import json
import os
import subprocess
import sys
import tempfile

try:
    import junitparser
except ImportError:
    # Debian's package lives with Debian's interpreter
    sys.path.append("/usr/lib/python3/dist-packages")
    import junitparser


def xml_safe(s):
    """what XML 1.0 can carry: other control characters become U+FFFD"""
    return "".join("\ufffd" if (ord(c) < 0x20 and c not in "\t\n\r") or c in "\ufffe\uffff"
                   else c for c in s)


def num(x):
    return "none" if x is None else "%g" % x


def verdict_line(v):
    t = "" if v["first_fail_s"] is None else ", first failing at t=%s s" % num(v["first_fail_s"])
    return "%s (%s): measured %s, bound %s%s: %s" % (v["name"], v["status"], num(v["measured"]),
                                                    num(v["bound"]), t, v["message"])


def expected_problem(case):
    """(tag, message, text lines) the docs' rules give for a case"""
    bad = "error" if case["status"] == "error" else "fail"
    at_fault = [v for v in case["expectations"] if v["status"] == bad]
    if case["status"] == "error" and case["error"]:
        msg = case["error"]
    elif at_fault:
        v = at_fault[0]
        named = "" if v["name"] == v["kind"] else v["name"] + ": "
        msg = "%s%s%s" % (named, v["message"], " (and more)" if len(at_fault) > 1 else "")
    else:
        msg = "error" if bad == "error" else "failed"
    lines = ([case["error"]] if case["status"] == "error" and case["error"] else [])
    lines += [verdict_line(v) for v in case["expectations"] if v["status"] != "pass"]
    return ("error" if bad == "error" else "failure"), msg, lines


def main():
    selftest = sys.argv[1]
    with tempfile.TemporaryDirectory() as d:
        jpath, xpath = os.path.join(d, "r.json"), os.path.join(d, "r.xml")
        subprocess.run([selftest, jpath, xpath], check=True)
        with open(jpath, encoding="utf-8") as f:
            report = json.load(f)
        xml = junitparser.JUnitXml.fromfile(xpath)

    cases = report["cases"]
    summary = report["summary"]
    assert xml.tests == summary["cases"] == len(cases), (xml.tests, summary)
    assert xml.failures == summary["failed"], (xml.failures, summary)
    assert xml.errors == summary["errors"], (xml.errors, summary)
    walls = [c["wall_s"] or 0.0 for c in cases]
    assert abs(xml.time - sum(walls)) < 5e-3 * len(cases), (xml.time, walls)

    order = []
    for c in cases:
        if c["suite"] not in order:
            order.append(c["suite"])
    suites = list(xml)
    assert [s.name for s in suites] == order, ([s.name for s in suites], order)

    checked = 0
    for s in suites:
        mine = [c for c in cases if c["suite"] == s.name]
        tcs = list(s)
        assert s.tests == len(mine) == len(tcs), (s.name, s.tests, len(mine))
        assert s.failures == sum(c["status"] == "fail" for c in mine), s.name
        assert s.errors == sum(c["status"] == "error" for c in mine), s.name
        for c, tc in zip(mine, tcs):
            assert tc.classname == c["suite"] and tc.name == c["name"], (tc.classname, tc.name)
            assert abs(tc.time - (c["wall_s"] or 0.0)) < 1e-3, (tc.name, tc.time, c["wall_s"])
            results = tc.result if isinstance(tc.result, list) else [tc.result] if tc.result else []
            if c["status"] == "pass":
                assert results == [], (tc.name, results)
                continue
            assert len(results) == 1, (tc.name, results)
            tag, msg, lines = expected_problem(c)
            r = results[0]
            want_type = junitparser.Error if tag == "error" else junitparser.Failure
            assert isinstance(r, want_type), (tc.name, type(r))
            assert r.message == xml_safe(msg), (tc.name, r.message, xml_safe(msg))
            got_lines = r.text.rstrip("\n").split("\n") if r.text else []
            want_lines = xml_safe("\n".join(lines)).split("\n")
            assert got_lines == want_lines, (tc.name, got_lines, want_lines)
            for v in c["expectations"]:
                if v["status"] == "fail":
                    assert v["name"] in r.text and num(v["measured"]) in r.text, v["name"]
            checked += 1
    assert checked == sum(c["status"] != "pass" for c in cases)
    print("junit consumer: %d suites, %d cases, %d failures and errors checked"
          % (len(suites), len(cases), checked))


if __name__ == "__main__":
    main()
