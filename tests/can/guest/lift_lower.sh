# lift_lower.sh (guest) - the paper's lift-lower cycle over vcan0 at 1 kHz SYNC:
# pamcan-testmaster (the rig master as pamhild runs it) against pamrig-emu;
# fill at 0 s, exhaust at 4 s, stop at 8 s; the measured headline figures and
# trace must match the plant run offline within 5 %, with no allocation in
# the loop. Run by qemu-run.sh (suite "can").
NODE="--can node_id=5"
SLACK="--can pdo_stale_syncs=1000" # TCG: the emulator may answer many periods late
# the emulator steps its plant 1 ms per SYNC: differentiate on that time base
VEL="--can velocity_period_ms=1"
pamrig-emu -i vcan0 $NODE --no-stdin --log /tmp/emu.log --trace /tmp/emu.csv &
emu=$!
pamcan-testmaster -i vcan0 $NODE $SLACK $VEL --cycle 0:4:8 --compare --tol 0.05 --events --trace /tmp/master.csv
rc=$?
kill $emu; wait $emu
echo "--- emulator log"; cat /tmp/emu.log
echo "--- measured vs offline, every 500th period"
awk -F, 'NR == 1 || (NR - 1) % 500 == 0' /tmp/master.csv
grep -q ' EXIT ' /tmp/emu.log || { echo "FAIL: emulator did not exit cleanly"; rc=1; }
exit $rc
