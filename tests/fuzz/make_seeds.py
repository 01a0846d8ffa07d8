#!/usr/bin/env python3
"""make_seeds.py - writes the binary seed inputs of fuzz_validate and fuzz_can
into tests/fuzz/corpus/<target>/seed-*.bin, in the input layouts the targets'
top comments describe (fuzz_config's seeds are plain INI files and
fuzz_case's YAML case files, written by hand). Every valid sample and frame kind, and a few invalid ones: the CAN
frames are docs/can.md's byte vectors (node 5). Run it after changing a
layout; regression inputs (regress-*) are never touched.

    python3 tests/fuzz/make_seeds.py
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def u8(v):
    return struct.pack("<B", v & 0xFF)


def u16(v):
    return struct.pack("<H", v & 0xFFFF)


def u32(v):
    return struct.pack("<I", v & 0xFFFFFFFF)


def u64(v):
    return struct.pack("<Q", v & 0xFFFFFFFFFFFFFFFF)


def dbl(v):
    """fuzz_bytes.h fb_double: a selector >= 16, then the 8 raw bytes."""
    return u8(0xFF) + struct.pack("<d", v)


SPECIAL_NAN, SPECIAL_INF, SPECIAL_BOUND_UP = 0, 2, 13


def special(i):
    return u8(i)


def write(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "seed-" + name + ".bin"), "wb") as f:
        f.write(data)


# ---------------------------------------------------------------- validate
VALVE, OPERATOR, DIST, STEP, CMD, FORGET, CDR, ROUND = range(8)


def tag(kind, writer=0):
    return u8(kind | writer << 3)


def header(rig=1, force_sel=1, lockstep=False):
    return u16(rig) + u8(force_sel) + u8(1 if lockstep else 0)


def valve(rig, seq, mode, u, t=0):
    return u32(rig) + u64(seq) + u64(t) + u32(mode) + (u if isinstance(u, bytes) else dbl(u))


def operator(rig, seq, force, t=0):
    return u32(rig) + u64(seq) + u64(t) + (force if isinstance(force, bytes) else dbl(force))


def dist(rig, seq, kind, at, value, channel=0):
    at = at if isinstance(at, bytes) else dbl(at)
    return u32(rig) + u64(seq) + u64(0) + u32(kind) + at + dbl(value) + u32(channel)


def step(rig, seq, periods, vseq=0, oseq=0):
    return u32(rig) + u64(seq) + u32(periods) + u64(vseq) + u64(oseq)


def cmd(rig, seq, kind, arg=b""):
    return u32(rig) + u64(seq) + u32(kind) + u16(len(arg)) + arg


def cdr1_le(fields, big_endian=False):
    """XCDR1: (format, value) pairs, each aligned to its size, after the
    encapsulation header (CDR_LE 0x0001 or CDR_BE 0x0000)."""
    e = ">" if big_endian else "<"
    out = b""
    for fmt, v in fields:
        if fmt == "str":
            b = v + b"\0"
            out += b"\0" * (-len(out) % 4) + struct.pack(e + "I", len(b)) + b
            continue
        size = struct.calcsize(e + fmt)
        out += b"\0" * (-len(out) % size) + struct.pack(e + fmt, v)
    return (b"\x00\x00" if big_endian else b"\x00\x01") + b"\x00\x00" + out


def cdr_record(topic, payload, writer=0):
    return tag(CDR, writer) + u8(topic) + u16(len(payload)) + payload


def validate_seeds():
    w = lambda name, data: write("fuzz_validate", name, data)
    w("valve-ok", header() + b"".join(
        tag(VALVE, 1) + valve(1, s, m, u) for s, m, u in
        [(1, 3, 0.5), (2, 0, 0.0), (3, 1, -1.0), (4, 2, 1.0), (5, 3, -0.25)]))
    w("valve-order", header() + tag(VALVE, 1) + valve(1, 10, 3, 0.1) +
      tag(VALVE, 1) + valve(1, 10, 3, 0.1) + tag(VALVE, 1) + valve(1, 9, 3, 0.1) +
      tag(VALVE, 2) + valve(1, 1, 1, 0.0) + tag(FORGET, 1) + u8(0) +
      tag(VALVE, 1) + valve(1, 1, 3, 0.2))
    w("valve-bad", header() + tag(VALVE, 1) + valve(1, 1, 7, 0.0) +
      tag(VALVE, 1) + valve(1, 2, -1, 0.0) + tag(VALVE, 1) + valve(1, 3, 3, 1.5) +
      tag(VALVE, 1) + valve(1, 4, 3, special(SPECIAL_NAN)) +
      tag(VALVE, 1) + valve(1, 5, 3, special(SPECIAL_BOUND_UP)) +
      tag(VALVE, 1) + valve(2, 6, 3, 0.0))
    # 17 writers: the tracker's 16 slots overflow
    w("valve-writers", header() + b"".join(
        tag(VALVE, i) + valve(1, 100 + i, 1, 0.0) for i in range(17)) +
      b"".join(tag(VALVE, i) + valve(1, 50, 1, 0.0) for i in range(17)))
    w("operator", header() + tag(OPERATOR, 3) + operator(1, 1, 50.0) +
      tag(OPERATOR, 3) + operator(1, 2, -200.0) + tag(OPERATOR, 3) + operator(1, 3, 200.5) +
      tag(OPERATOR, 3) + operator(1, 4, special(SPECIAL_INF)) +
      tag(OPERATOR, 3) + operator(1, 4, 0.0) + tag(FORGET, 3) + u8(0x80) +
      tag(OPERATOR, 3) + operator(1, 1, 1.0))
    w("operator-limit", header(rig=7, force_sel=255) + tag(OPERATOR, 1) + operator(7, 1, 9999.0) +
      tag(OPERATOR, 1) + operator(7, 2, 10001.0) + tag(OPERATOR, 1) + operator(1, 3, 1.0))
    w("disturbance-ok", header() + b"".join(tag(DIST) + dist(1, i + 1, *a) for i, a in enumerate([
        (0, 3.0, 0.0), (1, -1.0, 20.0), (2, 1.0, 0.01, 1), (2, 1.0, 5e4, 0), (3, 0.5, 0.0, 1),
        (4, 2.0, 0.0), (5, 1.0, 1e-5), (6, -1.0, 0.0), (7, 1.0, 0.001, 1), (7, 1.0, 5e3, 0),
        (7, 2.0, 0.0, 1)])))
    w("disturbance-bad", header() + b"".join(tag(DIST) + dist(1, i + 1, *a) for i, a in enumerate([
        (1, 1.0, -1.0), (1, 1.0, 2000.0), (2, 1.0, 2.0, 1), (2, 1.0, 2e6, 0), (3, 1.0, 0.0, 2),
        (5, 1.0, 0.01), (9, 1.0, 0.0), (-1, 1.0, 0.0), (0, 2e6, 0.0), (7, 1.0, -0.001, 1),
        (7, 1.0, 2e6, 0), (7, 1.0, 0.001, 2), (8, 1.0, 0.0)])) +
      tag(DIST) + dist(1, 20, 0, special(SPECIAL_NAN), 0.0))
    w("step", header(lockstep=True) + tag(STEP) + step(1, 1, 1, 5, 3) +
      tag(STEP) + step(1, 2, 100000) + tag(STEP) + step(1, 3, 0) + tag(STEP) + step(1, 4, 100001))
    w("step-no-lockstep", header() + tag(STEP) + step(1, 1, 1))
    w("server-command", header() + tag(CMD) + cmd(1, 1, 0) +
      tag(CMD) + cmd(1, 2, 1, b"/tmp/pamhil-rec.csv") + tag(CMD) + cmd(1, 3, 1) +
      tag(CMD) + cmd(1, 4, 2) + tag(CMD) + cmd(1, 5, 3) + tag(CMD) + cmd(1, 6, 4) +
      tag(CMD) + cmd(1, 7, 1, b"\0hidden") + tag(CMD) + cmd(1, 8, 1, b"x" * 300))
    # the wire: Cyclone's normalizer and reader
    w("cdr-valve", header() + cdr_record(0, cdr1_le(
        [("I", 1), ("Q", 1), ("q", 123), ("i", 3), ("d", 0.5)]), 1) +
      cdr_record(0, cdr1_le([("I", 1), ("Q", 2), ("q", 0), ("i", 2), ("d", 0.0)],
                            big_endian=True), 1) +
      cdr_record(0, b"\x00\x07\x00\x00" + struct.pack("<IQqid", 1, 3, 0, 3, -0.5), 1) +
      cdr_record(0, cdr1_le([("I", 1), ("Q", 4)]), 1))  # truncated
    w("cdr-operator", header() + cdr_record(1, cdr1_le(
        [("I", 1), ("Q", 1), ("q", 0), ("d", 150.0)]), 2) +
      cdr_record(1, cdr1_le([("I", 1), ("Q", 2), ("q", 0), ("d", math.inf)]), 2))
    w("cdr-disturbance", header() + cdr_record(2, cdr1_le(
        [("I", 1), ("Q", 1), ("q", 0), ("i", 1), ("d", 1.0), ("d", 25.0), ("i", 0)])))
    w("cdr-step", header(lockstep=True) + cdr_record(3, cdr1_le(
        [("I", 1), ("Q", 1), ("I", 10), ("Q", 0), ("Q", 0)])))
    w("cdr-server-command", header() + cdr_record(4, cdr1_le(
        [("I", 1), ("Q", 1), ("i", 1), ("str", b"/tmp/rec.csv")])) +
      cdr_record(4, cdr1_le([("I", 1), ("Q", 2), ("i", 1), ("str", b"y" * 300)])) +
      cdr_record(4, cdr1_le([("I", 1), ("Q", 3), ("i", 1)]) + struct.pack("<I", 4) + b"abcd"))
    w("round-trip", header(lockstep=True) + tag(ROUND, 1) + u8(0) + valve(1, 1, 3, 0.75) +
      tag(ROUND, 2) + u8(1) + operator(1, 1, -20.0) + tag(ROUND) + u8(2) + dist(1, 1, 2, 1.0, 0.02, 1) +
      tag(ROUND) + u8(3) + step(1, 1, 2) + tag(ROUND) + u8(4) + cmd(1, 1, 1, b"/tmp/x.csv") +
      tag(ROUND, 1) + u8(0) + valve(1, 2, 3, special(SPECIAL_NAN)))


# ---------------------------------------------------------------- can
FRAME, NODE, TIME, UPDATE, TX, ERROR, SAMPLES, LINK = range(8)
KEY = {k: i for i, k in enumerate([
    "node_id", "heartbeat_timeout_ms", "heartbeat_period_ms", "pdo_stale_syncs", "nmt_retry_ms",
    "sync_counter", "velocity_filter_ms", "velocity_period_ms", "p_atm", "lever_K", "do_bytes",
    "di_bytes", "ao_channels", "ai_channels", "bit_fill", "bit_exhaust", "bit_damper", "bit_prop",
    "in_bit_lower_stop", "in_bit_upper_stop", "in_bit_damper", "pressure_channel",
    "pressure_raw_min", "pressure_raw_max", "pressure_value_min", "pressure_value_max",
    "pressure_unit", "pressure_reference", "position_channel", "position_raw_min",
    "position_raw_max", "position_value_min", "position_value_max", "position_unit",
    "position_quantity", "prop_channel", "prop_raw_min", "prop_raw_max", "fd", "rx_filter"])}
NAMED = {"pressure_unit", "pressure_reference", "position_unit", "position_quantity", "fd",
         "rx_filter"}
DOUBLES = {"velocity_filter_ms", "velocity_period_ms", "p_atm", "lever_K", "pressure_value_min",
           "pressure_value_max", "position_value_min", "position_value_max"}


def can_header(settings=(("node_id", 5),), t0=1_000_000_000):
    out = u8(len(settings))
    for k, v in settings:
        out += u8(KEY[k])
        out += u8(v) if k in NAMED else dbl(v) if k in DOUBLES else u32(v)
    return out + u64(t0)


def frame(text, fd=False, flags=0):
    """candump -L text 'ID#HEX' (ID in hex: 3 digits standard, 8 extended)."""
    i, d = text.split("#")
    can_id = int(i, 16) | (0x80000000 if len(i) == 8 else 0)
    data = bytes.fromhex(d)
    return u8(FRAME) + u32(can_id) + u8(len(data)) + u8((0x80 | flags) if fd else 0) + data


def raw_frame(can_id, data, fd=False):
    return u8(FRAME) + u32(can_id) + u8(len(data)) + u8(0x80 if fd else 0) + data


def ms(n):
    """time += n ms, as u16 << shift ns (rounded down to what fits)."""
    ns, shift = int(n * 1e6), 0
    while ns >> shift > 0xFFFF:
        shift += 1
    return u8(TIME | shift << 3) + u16(ns >> shift)


def tx(mode, u, damper=False, sync=True):
    return u8(TX | (0 if sync else 8)) + u8(mode) + (u if isinstance(u, bytes) else dbl(u)) + \
        u8(1 if damper else 0)


def err(cls, data=b"\0" * 8):
    return u8(ERROR) + u32(cls) + data


def period(tpdo2="285#004B606D", tpdo1="185#00", mode=3, u=0.5):
    return tx(mode, u) + ms(1) + frame(tpdo1) + frame(tpdo2) + u8(UPDATE)


CAN_ERR_CRTL, CAN_ERR_PROT, CAN_ERR_BUSOFF, CAN_ERR_BUSERROR = 0x04, 0x08, 0x40, 0x80
CAN_ERR_RESTARTED, CAN_ERR_CNT = 0x100, 0x200


def can_seeds():
    w = lambda name, data: write("fuzz_can", name, data)
    boot = u8(UPDATE) + frame("705#00") + tx(1, 0.0) + ms(1) + frame("705#7F") + \
        u8(UPDATE) + tx(1, 0.0) + frame("705#05") + u8(UPDATE)
    w("lift-lower", can_header() + boot + b"".join(
        period(tpdo2="285#%s" % (struct.pack("<hh", p, x).hex().upper()), mode=m, u=u)
        for p, x, m, u in [(0, 0, 2, 0.0), (8000, -800, 2, 0.0), (19200, 28000, 1, 0.0),
                           (19200, 28000, 3, 0.5), (16000, 20000, 0, 0.0), (0, 0, 1, 0.0)]) +
      u8(SAMPLES | 8 << 3) + u8(SAMPLES | 31 << 3))
    # every frame of docs/can.md (n = 5)
    docs = ["000#0105", "000#8105", "000#8000", "080#", "080#07", "705#00", "705#7F", "705#05",
            "705#04", "085#1082110305000000", "085#3081010000000000", "085#0000000000000000",
            "205#02", "205#06", "205#00", "205#04", "205#01", "205#05", "205#08", "205#0C",
            "305#803E", "305#007D", "305#0000", "305#C05D", "305#E02E", "305#FF7F",
            "185#01", "185#06", "285#004B606D", "285#401FE0FC", "285#00000000", "285#004B60",
            "285#004B606D00", "285#FF7F606D", "285#00000080"]
    w("docs-frames", can_header() + b"".join(frame(f) + u8(UPDATE) for f in docs))
    w("bad-frames", can_header() + frame("123#00") + frame("705#03") + frame("705#85") +
      frame("705#0505") + frame("000#0305") + frame("000#0180") + frame("080#00") +
      frame("080#F1") + frame("205#03") + frame("00000285#004B606D") +
      raw_frame(0x40000285, b"") + raw_frame(0x285, b"\x00\x4b\x60\x6d", fd=True) +
      frame("285#004B606D", fd=True, flags=0x03) + raw_frame(0x285, bytes(64), fd=True) + u8(UPDATE))
    w("heartbeat-loss", can_header([("node_id", 5), ("heartbeat_timeout_ms", 300)]) + boot +
      period() + u8(TIME | 15 << 3) + u16(0xFFFF) + u8(UPDATE) + frame("705#05") +
      u8(UPDATE) + ms(301) + u8(UPDATE) + frame("705#00") + tx(1, 0.0) + u8(UPDATE))
    w("pdo-stale", can_header([("node_id", 5), ("pdo_stale_syncs", 3)]) + boot +
      period() + tx(1, 0.0) + tx(1, 0.0) + tx(1, 0.0) + u8(UPDATE) + tx(1, 0.0, sync=False) +
      frame("285#004B606D") + frame("285#004B606D") + u8(UPDATE))
    w("errors", can_header() + boot + period() +
      err(CAN_ERR_CRTL, b"\x00\x08" + b"\0" * 6) + u8(UPDATE) +
      err(CAN_ERR_CRTL | CAN_ERR_CNT, b"\x00\x20\x00\x00\x00\x00\x88\x00") + u8(UPDATE) +
      err(CAN_ERR_CRTL, b"\x00\x40" + b"\0" * 6) + u8(UPDATE) +
      err(CAN_ERR_PROT | CAN_ERR_BUSERROR | CAN_ERR_CNT, b"\0" * 6 + b"\x60\x00") +
      err(CAN_ERR_BUSOFF) + u8(UPDATE) + period() + err(CAN_ERR_RESTARTED) + u8(UPDATE) +
      u8(LINK | 8) + u8(UPDATE) + u8(LINK) + u8(UPDATE) + period())
    w("bad-commands", can_header([("node_id", 5), ("bit_prop", -1)]) + boot +
      tx(3, 0.5) + tx(9, 0.0) + tx(-1, 0.0, damper=True) + tx(3, u8(SPECIAL_NAN)) +
      tx(2, 2.0) + u8(UPDATE))
    w("config-arm-bar", can_header([("node_id", 9), ("pressure_unit", 3), ("pressure_value_max", 10.0),
                                    ("pressure_reference", 1), ("position_quantity", 1),
                                    ("position_unit", 1), ("position_value_min", -400.0)]) +
      u8(UPDATE) + frame("709#00") + tx(1, 0.0) + frame("709#05") + frame("189#07") +
      frame("289#004B606D") + tx(3, -0.25) + frame("289#401FE0FC") + u8(UPDATE) +
      u8(SAMPLES | 63 << 3))
    w("config-counter-fd", can_header([("node_id", 5), ("sync_counter", 16), ("fd", 1),
                                       ("velocity_period_ms", 1.0), ("ai_channels", 4),
                                       ("position_channel", 3)]) + boot +
      b"".join(tx(3, 0.1 * i) + frame("285#004B0000000060%02X" % (i * 16), fd=True) + u8(UPDATE)
               for i in range(1, 8)) + u8(SAMPLES | 63 << 3))


if __name__ == "__main__":
    validate_seeds()
    can_seeds()
    for t in ("fuzz_validate", "fuzz_can"):
        n = len([f for f in os.listdir(os.path.join(HERE, "corpus", t)) if f.startswith("seed-")])
        print("%s: %d seeds" % (t, n))
