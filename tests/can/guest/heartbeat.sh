# heartbeat.sh (guest) - NMT and heartbeat behaviour over vcan0: faults go
# to pamrig-emu's stdin (a fifo) from pamcan-testmaster, which measures on the
# guest clock when each status flag follows. heartbeat stop -> heartbeat_lost
# within the 300 ms timeout (and not before it) -> the master commands the
# safe output (HOLD + damper) and the node applies it; heartbeat resume;
# node reset -> boot-up -> NMT start again; TPDOs stop -> pdo_stale; the node
# falls to pre-operational -> NMT start again.
NODE="--can node_id=5 --can heartbeat_timeout_ms=300 --can heartbeat_period_ms=100"
SLACK="--can pdo_stale_syncs=100"  # TCG: answers may come tens of ms late
mkfifo /tmp/emu.in
pamrig-emu -i vcan0 $NODE --log /tmp/emu.log < /tmp/emu.in &
emu=$!
pamcan-testmaster -i vcan0 $NODE $SLACK --hold 6.5 --fifo /tmp/emu.in --safe-on-trip heartbeat_lost --events \
  --at 1.0:heartbeat-stop --expect heartbeat_lost:1000 \
  --at 2.0:heartbeat-resume --expect-fall heartbeat_lost:1000 \
  --at 2.5:reset --expect not_ready:1000 --expect-fall not_ready:1000 \
  --at 3.5:pdo-stop --expect pdo_stale:1000 \
  --at 4.5:pdo-resume --expect-fall pdo_stale:1000 \
  --at 5.0:preop --expect not_ready:1000 --expect-fall not_ready:1000 \
  --expect-count bootups:1 --expect-count nmt_starts:3 --expect-count heartbeat_losses:1 \
  --expect-clear heartbeat_lost
rc=$?
kill $emu; wait $emu
echo "--- emulator log"; cat /tmp/emu.log
# the safe command reached the node after the heartbeat stop
# (the first damper=1 of the run comes after the stop and before the resume)
awk '/APPLY .*damper=1/ && !seen {seen=1; ok=f && !r} /FAULT heartbeat-stop/ {f=1}
     /FAULT heartbeat-resume/ {r=1} END {exit !ok}' /tmp/emu.log \
  && echo "PASS: the node applied HOLD + damper after the heartbeat stop" \
  || { echo "FAIL: the node did not apply HOLD + damper between heartbeat stop and resume"; rc=1; }
grep -c 'BOOT node=5' /tmp/emu.log | awk '{ if ($1 >= 2) print "PASS: node booted " $1 " times (start + reset)"; else { print "FAIL: node booted " $1 " times"; exit 1 } }' || rc=1
exit $rc
