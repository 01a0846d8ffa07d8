# bus_errors.sh (guest) - error frames and bus-off on vcan0. vcan has no
# controller, so pamrig-emu writes the error frames a controller would report
# (CAN_ERR_FLAG frames: a raw socket on vcan may send them, and sockets with
# CAN_RAW_ERR_FILTER receive them) and takes the interface down for a
# link-level bus loss. The master must raise and clear bus_off, error_passive
# and error_warning, and count the emulator's malformed frames by reason.
NODE="--can node_id=5 --can rx_filter=all"
mkfifo /tmp/emu.in
pamrig-emu -i vcan0 $NODE --log /tmp/emu.log < /tmp/emu.in &
emu=$!
pamcan-testmaster -i vcan0 $NODE --hold 5.5 --fifo /tmp/emu.in --events \
  --at 0.5:bus-off:0.3 --expect bus_off:300 --expect-fall bus_off:300-1000 \
  --at 1.5:error-passive:0.3 --expect error_passive:300 --expect-fall error_passive:300-1000 \
  --at 2.3:error-burst:20 --expect error_warning:300 --expect error_passive:300 \
  --expect-fall error_passive:1500 --expect-fall error_warning:2000 \
  --at 3.8:link-down:0.3 --expect link_down:300 --expect bus_off:300 --expect-fall bus_off:300-1200 \
  --at 4.8:garbage \
  --expect-count bus_offs:2 --expect-count error_passives:2 --expect-count bus_errors:20 \
  --expect-count rejected:5 --expect-count rejected_unknown_id:1 --expect-count rejected_length:1 \
  --expect-count rejected_range:1 --expect-count rejected_value:1 --expect-count rejected_format:1 \
  --expect-clear bus_off --expect-clear error_passive --expect-clear link_down
rc=$?
kill $emu; wait $emu
echo "--- emulator log"; cat /tmp/emu.log
/usr/sbin/ip link show vcan0 | grep -q 'state UP\|,UP' && echo "PASS: vcan0 is up again" \
  || { echo "FAIL: vcan0 left down"; rc=1; }
exit $rc
