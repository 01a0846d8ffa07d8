# rig_common.sh (guest, sourced) - what the pamhild rig-mode guest scripts
# share: one INI file for pamhild and pamrig-emu, starting and stopping them,
# PASS/FAIL bookkeeping and number extraction from the JSON pamctl and
# pamsim print. qemu-run.sh copies it to /etc/pamhil/rig_common.sh.
#
# The guest is one machine with one clock: every time compared here is the
# guest's CLOCK_MONOTONIC (pamrig-emu's log, pamhild's PlantState.t_mono_ns).
# TCG stalls of tens of ms happen, so bounds are generous.

RC=0
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; RC=1; }

# the rig: node 5 with the default mapping (docs/can.md's byte vectors).
# RIG_RATE (Hz, default 500): the functional tests run the rig at half the
# benchmark's 1 kHz, so that a TCG guest on a busy two-core host keeps up
# (at 1 kHz a loaded host left the guest at 40 % of real time and the
# controller seconds behind); the 1 kHz path is bench_can_latency.sh's.
RIG_RATE=${RIG_RATE:-500}
RIG_PERIOD_MS=$(awk -v r=$RIG_RATE 'BEGIN { print 1000 / r }')
RIG_INI=/tmp/rig.ini
# write_rig_ini [extra INI lines...] - [server] rig mode on vcan0, the [can]
# keys both programs read, and the [safety] margins a TCG guest needs
write_rig_ini() {
  cat > $RIG_INI <<INI
[server]
mode = rig
rate_hz = $RIG_RATE
[can]
iface = vcan0
node_id = 5
; pamrig-emu steps its plant one period per SYNC whatever the wall clock
; does: differentiate on that time base (docs/can.md, "Velocity")
velocity_period_ms = $RIG_PERIOD_MS
; TCG: the node may answer tens of ms late and heartbeats come late
pdo_stale_syncs = 200
heartbeat_timeout_ms = 500
[safety]
; the controller streams at 200 Hz, but a TCG guest on a busy host runs at a
; third of real time with stalls of 0.2 s: no false watchdog trips
watchdog_timeout_s = 2
INI
  for l in "$@"; do echo "$l" >> $RIG_INI; done
}

# start_emu LOG [pamrig-emu options...] - a fresh node (at rest, booting),
# SCHED_FIFO above pamhild: a real node answers SYNC whatever the master's
# machine is doing. Pinned to EMU_CPU (default 0, the core of pamhild's DDS
# threads, which it preempts; on pamhild's RT core 1 it would stretch every
# period: most periods overran in the guest). A TCG vCPU that the busy host
# deschedules still makes the node answer late now and then.
# Faults from the fifo /tmp/emu.in. Sets EMU_PID.
start_emu() {
  log=$1; shift
  [ -p /tmp/emu.in ] || mkfifo /tmp/emu.in
  taskset -c ${EMU_CPU:-0} pamrig-emu --config $RIG_INI --period-ms $RIG_PERIOD_MS \
    --rt ${EMU_PRIO:-90} --log "$log" "$@" < /tmp/emu.in &
  EMU_PID=$!
  exec 7> /tmp/emu.in # keep the fifo open: the emulator sees no EOF
}
# emu_fault TEXT - one fault line to the emulator, at once
emu_fault() { echo "$*" >&7; }

# start_hild LOG [pamhild options...] - pamhild in rig mode; sets HILD_PID.
# Says whether it got SCHED_FIFO (it runs anyway if not).
start_hild() {
  log=$1; shift
  pamhild --config $RIG_INI "$@" > "$log" 2>&1 &
  HILD_PID=$!
  for i in $(seq 50); do
    grep -q 'serving rig' "$log" && break
    kill -0 $HILD_PID 2>/dev/null || break
    sleep 0.1
  done
  if grep -q 'RT thread: SCHED_FIFO' "$log"; then echo "note: pamhild runs SCHED_FIFO in the guest"
  else echo "note: pamhild has no SCHED_FIFO in the guest, running anyway: $(grep -m1 'SCHED_FIFO' "$log")"; fi
  grep -q 'serving rig' "$log" || { fail "pamhild did not start"; cat "$log"; }
}

# stop PID... - SIGTERM and wait
stop() { for p in "$@"; do kill $p 2>/dev/null; wait $p 2>/dev/null; done; }
stop_emu() { exec 7>&-; stop $EMU_PID; }

# jnum FILE KEY - a number of a flat JSON object ("key": value)
jnum() { sed -n "s/.*\"$2\": *\([-0-9.eE+]*\).*/\1/p" "$1" | head -1; }
# jstr FILE KEY - a string of a JSON object (first occurrence)
jstr() { sed -n "s/.*\"$2\": *\"\([^\"]*\)\".*/\1/p" "$1" | head -1; }

# within WHAT GOT WANT REL - |GOT - WANT| <= REL |WANT|
within() {
  if awk -v g="$2" -v w="$3" -v r="$4" 'BEGIN { d = g - w; if (d < 0) d = -d; a = w < 0 ? -w : w;
      exit !(g != "" && d <= r * a) }'; then
    pass "$1: $2 vs $3 ($(awk -v g="$2" -v w="$3" 'BEGIN { printf "%+.2f %%", 100 * (g - w) / w }'))"
  else fail "$1: $2 vs $3: not within $(awk -v r="$4" 'BEGIN { print 100 * r }') %"; fi
}

# emu_ns LOG PATTERN [AFTER_NS] - guest monotonic ns of the first log line
# matching PATTERN (awk regex) after AFTER_NS (default 0)
emu_ns() {
  awk -v p="$2" -v a="${3:-0}" '$1 == "EMU" && $2 > a && $0 ~ p { print $2; exit }' "$1"
}

# pctl FILE P - the P-quantile (0..1) of the numbers in FILE, one per line
pctl() { sort -g "$1" | awk -v p="$2" '{ v[NR] = $1 } END { i = int(p * NR + 0.5); if (i < 1) i = 1; if (i > NR) i = NR; print v[i] }'; }
