# rig_faults.sh (guest) - CAN faults from pamrig-emu reach pamhild's safety
# layer in rig mode. A controller (pamctl valve fill, streaming) holds the arm
# up; then, one after the other: heartbeat stop, bus-off (the node silent for
# a while), an error-frame burst (error passive). Each must give
#  - a SafetyEvent with its cause (can_heartbeat, can_bus_off,
#    can_error_passive; pamctl safety status --json);
#  - the safe valve command (HOLD, RPDO1 205#00) at the node, timed from the
#    fault to the node applying it, both on the emulator's log (one clock);
#  - the controller's commands refused (ServerStatus rejected.blocked grows,
#    the node stays in HOLD) and a safety reset refused while the cause is
#    present, accepted once it is gone; then FILL reaches the node again.
. /etc/pamhil/rig_common.sh

HB_TIMEOUT_MS=$RIG_HB_TIMEOUT_MS # rig_common.sh's heartbeat_timeout_ms
HB_PERIOD_MS=100
rig_rate_choose
write_rig_ini
start_emu /tmp/emu.log
start_hild /tmp/hild.log
pamctl valve fill --repeat 200 --for 900s > /tmp/ctl.out 2>&1 &
ctl_pid=$!

# lines of the emulator log after line $1 (the log of one phase)
log_after() { awk -v n="$1" 'NR > n' /tmp/emu.log; }
lines() { wc -l < /tmp/emu.log; }
applied_after() { log_after "$1" | grep -q "APPLY valve=$2"; }
# the node's outputs now are valve $1 (its last APPLY line)
node_is() { [ "$(grep 'APPLY valve=' /tmp/emu.log | tail -1 | sed 's/.*APPLY valve=\([a-z]*\).*/\1/')" = "$1" ]; }
# every pamctl call is a new DDS participant: discovery takes seconds in a
# TCG guest on a busy host
ctl() { pamctl --timeout 30s "$@"; }
# ServerStatus (state, rejected.blocked) and the SafetyEvent history
status_json() { ctl status --json > /tmp/status.json 2>&1; }
safety_json() { ctl safety status --json > /tmp/safety.json 2>&1; }
event_cause() { sed 's/.*"last_event"://' /tmp/safety.json | sed -n 's/^[^}]*"cause": *"\([^"]*\)".*/\1/p'; }
# tripped, and the last SafetyEvent has cause $1 (pamctl waits for the
# TRANSIENT_LOCAL history the status names; retried: the first status may
# still be the one from before the trip)
event_is() { safety_json; [ "$(jstr /tmp/safety.json state)" = tripped ] && [ "$(event_cause)" = "$1" ]; }

# fault_case NAME FAULT CAUSE MAX_MS MIN_MS [CLEAR] - inject FAULT at the
# node, check the trip, the safe valve, the refusals; CLEAR given: a reset is
# refused first, then the fault CLEAR is sent; then the reset once the cause
# is gone, and the controller's FILL at the node again
fault_case() {
  name=$1 fault=$2 cause=$3 max_ms=$4 min_ms=$5 clear=$6
  echo "--- $name"
  # each case starts where the one before left the rig
  [ $RC = 0 ] || { echo "(not run: an earlier case failed)"; return; }
  # the start: safety normal and the controller's FILL at the node
  status_json
  [ "$(jstr /tmp/status.json safety_state)" = normal ] \
    || fail "$name: tripped before the fault ($(jstr /tmp/status.json safety_cause))"
  b0=$(jnum /tmp/status.json blocked)
  wait_until 60 node_is fill || fail "$name: the node is not in FILL before the fault"
  n0=$(lines)
  emu_fault "$fault"
  wait_until 60 applied_after $n0 hold
  t_fault=$(log_after $n0 | awk '/ FAULT / { print $2; exit }')
  t_safe=$(log_after $n0 | awk '/APPLY valve=hold/ { print $2; exit }')
  if [ -z "$t_fault" ] || [ -z "$t_safe" ]; then
    fail "$name: no FAULT or no HOLD at the node after it"; log_after $n0; return
  fi
  ms=$(awk -v a="$t_fault" -v b="$t_safe" 'BEGIN { printf "%.1f", (b - a) / 1e6 }')
  echo "MEASURED: $name: fault -> safe valve (HOLD) at the node: $ms ms"
  awk -v m="$ms" -v lo="$min_ms" -v hi="$max_ms" 'BEGIN { exit !(m >= lo && m <= hi) }' \
    && pass "$name: safe valve at the node $ms ms after the fault (bounds $min_ms..$max_ms ms)" \
    || fail "$name: safe valve at the node $ms ms after the fault, not in $min_ms..$max_ms ms"
  grep -q "normal -> tripped: $cause " /tmp/hild.log && pass "$name: pamhild tripped on $cause" \
    || fail "$name: no '$cause' trip in pamhild's log"
  if [ -n "$clear" ]; then
    # the cause is still there: a reset must be refused
    if ctl safety reset > /tmp/reset.out 2>&1; then fail "$name: reset accepted with the cause present"
    else pass "$name: reset refused while the cause is present: $(cat /tmp/reset.out)"; fi
    emu_fault "$clear"
  fi
  wait_until 60 event_is $cause \
    && pass "$name: SafetyEvent cause $cause, state tripped (pamctl safety status)" \
    || { fail "$name: pamctl safety status: want tripped / $cause"; cat /tmp/safety.json; }
  # the controller streamed FILL all along: refused while tripped
  status_json
  b1=$(jnum /tmp/status.json blocked)
  [ -n "$b0" ] && [ -n "$b1" ] && [ "$b1" -gt "$b0" ] \
    && pass "$name: controller commands refused while tripped (ServerStatus blocked $b0 -> $b1)" \
    || fail "$name: blocked count did not grow while tripped ($b0 -> $b1)"
  applied_after $n0 fill && fail "$name: FILL reached the node while tripped"
  # the cause goes away (heartbeats / PDOs back, bus restarted, TEC down)
  n1=$(lines)
  if wait_until 60 ctl safety reset > /tmp/reset.out 2>&1; then
    pass "$name: reset accepted once the cause is gone: $(tail -1 /tmp/reset.out)"
  else fail "$name: reset refused after the cause went: $(cat /tmp/reset.out)"; fi
  wait_until 60 applied_after $n1 fill && pass "$name: FILL reaches the node again after the reset" \
    || fail "$name: FILL did not reach the node after the reset"
}

# heartbeat: lost HB_TIMEOUT_MS after the last heartbeat, which came at most
# one producer period before the stop; upper bound: TCG slack
fault_case heartbeat-stop heartbeat-stop can_heartbeat $((HB_TIMEOUT_MS + 1000)) \
  $((HB_TIMEOUT_MS - HB_PERIOD_MS - 50)) heartbeat-resume
# bus-off: the error frame trips at the next period; the node stays silent
# (PDOs stale, heartbeats lost too) until a second, short bus-off ends with
# the restart (the emulator has no "restart now")
fault_case bus-off bus-off:60 can_bus_off 1000 0 bus-off:0.05
# an error burst: 20 bus errors take the node's TEC to 160 (error passive);
# answered SYNCs bring it back below 128 within ~35 ms
fault_case error-burst error-burst:20 can_error_passive 1000 0

stop $ctl_pid
stop $HILD_PID
stop_emu
echo "--- pamhild"; cat /tmp/hild.log
echo "--- emulator"; cat /tmp/emu.log
exit $RC
