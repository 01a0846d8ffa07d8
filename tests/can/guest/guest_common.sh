# guest_common.sh (guest, sourced) - waits on conditions for every guest
# script of the suite "can" (qemu-run.sh copies it to
# /etc/pamhil/guest_common.sh). A TCG guest runs at a fraction of real time
# that depends on the host's processor and load: never sleep a fixed time
# hoping that something is ready; wait until it provably is, with a bound in
# guest seconds that only ends a run that is failing anyway.

# uptime_s - the guest's seconds since boot (its CLOCK_MONOTONIC, /proc/uptime)
uptime_s() { cut -d' ' -f1 /proc/uptime; }

# wait_until SECONDS COMMAND... - retry COMMAND (every 0.05 s) until it
# succeeds (0) or SECONDS of guest uptime have passed (1); wait_until_slow:
# every 0.2 s, for a COMMAND that costs (it shares the guest's CPUs)
wait_every() {
  _we_step=$1
  _we_end=$(awk -v t="$2" '{ print $1 + t }' /proc/uptime); shift 2
  until "$@"; do
    awk -v e="$_we_end" '{ exit !($1 >= e) }' /proc/uptime && return 1
    sleep $_we_step
  done
}
wait_until() { wait_every 0.05 "$@"; }
wait_until_slow() { wait_every 0.2 "$@"; }

# A marker frame on the bus, id 0x7FF: no frame of docs/can.md uses it (the
# highest CANopen id of a node is its heartbeat, 0x77F for node 127).
# Scripts that check a dump drop these lines first (drop_marks).
MARK_ID=7FF
# dump_has_mark FILE DATA - FILE (candump -L) holds the marker with DATA
dump_has_mark() { grep -q " $MARK_ID#$2\$" "$1"; }
# send_mark IFACE DATA; dump_has_mark FILE DATA - one marker frame, then look
mark_seen() { cansend "$1" "$MARK_ID#$3" && dump_has_mark "$2" "$3"; }
# wait_dump_mark IFACE FILE DATA - send the marker until candump has written
# it to FILE: candump is listening (at the start), or every frame sent
# before it is in FILE (at the end: a socket receives in order). 1 after 60 s.
wait_dump_mark() { wait_until 60 mark_seen "$1" "$2" "$3"; }
# drop_marks FILE - FILE without the marker frames (to stdout)
drop_marks() { grep -v " $MARK_ID#" "$1"; }

# can_receivers IFACE - CAN receive filters registered on IFACE (every raw
# socket bound to it registers at least one, at bind time: from then on it
# queues every frame that matches, whenever its program reads)
can_receivers() {
  cat /proc/net/can/rcvlist_* 2>/dev/null | awk -v d="$1" '$1 == d { n++ } END { print n + 0 }'
}
# more_receivers IFACE N - more than N receive filters on IFACE
more_receivers() { [ "$(can_receivers "$1")" -gt "$2" ]; }
