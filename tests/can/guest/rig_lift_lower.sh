# rig_lift_lower.sh (guest) - the paper's lift-lower cycle in rig mode, all in
# the guest on vcan0: pamrig-emu (the node, fresh: at rest), pamhild --mode
# rig --can vcan0, and pamctl scenario lift-lower --json as the DDS
# controller (Cyclone pinned to the guest's lo). pamhild refuses the plant
# reset in rig mode, so pamctl starts the run from the rest the fresh node is
# in. The headline figures must be within 5 % of pamsim scenario lift-lower
# (the same plant offline); every PlantState must be flagged measured and the
# measured - twin residual, aligned on the lag of the node's answers, must stay
# small; no safety trip during the run.
. /etc/pamhil/rig_common.sh
rig_rate_choose

# the reference: the same plant offline at the rig's rate (the 1 kHz
# figures differ from these by < 0.01 %)
pamsim scenario lift-lower --json --rate $RIG_RATE > /tmp/sim.json || fail "pamsim scenario lift-lower"
echo "pamsim ($RIG_RATE Hz):  $(cat /tmp/sim.json)"

write_rig_ini
start_emu /tmp/emu.log --trace /tmp/emu.csv
start_hild /tmp/hild.log --record /tmp/rec.csv
pamctl --timeout 30s scenario lift-lower --json --verbose > /tmp/rig.json 2> /tmp/scenario.err
src=$?
# PlantState as a DDS client sees it, after the run (a second subscriber
# during the run would only load the guest)
rec_s=$(awk -v r=$RIG_RATE 'BEGIN { s = 200 / r; print (s > 1 ? s : 1) }') # 200 periods, >= 1 s
pamctl --timeout 30s record /tmp/states.csv --for ${rec_s}s > /tmp/record.out 2>&1
echo "pamhild rig ($RIG_RATE Hz): $(cat /tmp/rig.json)"
cat /tmp/scenario.err /tmp/record.out
[ $src = 0 ] && pass "pamctl scenario lift-lower in rig mode (exit 0)" || fail "pamctl scenario lift-lower exit $src"
grep -q 'safety layer was tripped' /tmp/scenario.err && fail "the safety layer tripped during the run"
grep -q 'PLANT_RESET: a real rig cannot be reset' /tmp/hild.log \
  && fail "pamctl asked a rig for a plant reset" || pass "pamctl did not ask the rig for a plant reset"

for k in max_arm_position_m max_arm_velocity_m_s lift_time_s; do
  within "$k rig vs sim" "$(jnum /tmp/rig.json $k)" "$(jnum /tmp/sim.json $k)" 0.05
done
# pamctl times the lowering from the PlantStates it received: when a starved
# guest drops the ones around the EXHAUST, it sees the EXHAUST applied late
# and the figure comes out short; then only the recording's figure (below)
# is judged
states_lost=0
grep -q 'PlantStates of the run were lost' /tmp/scenario.err && states_lost=1
if [ $states_lost = 0 ]; then
  within "lower_time_s rig vs sim" "$(jnum /tmp/rig.json lower_time_s)" "$(jnum /tmp/sim.json lower_time_s)" 0.05
else
  echo "note: PlantStates lost: pamctl's lower_time_s $(jnum /tmp/rig.json lower_time_s) not judged"
fi

# PlantState over DDS: every state flagged measured
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { n++; if ($c["measured"] != 1) u++ } END { print n + 0, u + 0 }' /tmp/states.csv > /tmp/states.sum
read n unmeasured < /tmp/states.sum
# (>= 50 of the 200 periods: a slow guest skips periods, UDP may drop some)
[ "$n" -ge 50 ] && [ "$unmeasured" = 0 ] && pass "all $n PlantStates (pamctl record, $rec_s s) flagged measured" \
  || fail "PlantStates: $unmeasured of $n not flagged measured (want >= 50, all measured)"

stop $HILD_PID # the recording is complete when pamhild has exited
# lower_time_s from pamhild's own recording (every period), as pam_headline
# takes it: the EXHAUST acts from the start of the first EXHAUST period after
# the FILL (the row before's t_s); landed at the first row after with
# X_M <= 1e-6 m, extrapolated from the row before with its velocity
rec_lower=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { t = $c["t_s"]; v = $c["valve_mode"]; X = $c["arm_position_m"]; V = $c["arm_velocity_m_s"] }
  filled && !ex && v == 0 { ex = 1; te = pt }
  ex && !done && t > te && X <= 1e-6 {
    tl = t; if (pt >= te && pv < 0) { tl = pt + px / -pv; if (tl < pt) tl = pt; if (tl > t) tl = t }
    printf "%.6g\n", tl - te; done = 1 }
  v == 2 { filled = 1 }
  { pt = t; px = X; pv = V }' /tmp/rec.csv)
within "lower_time_s (pamhild's recording) rig vs sim" "$rec_lower" "$(jnum /tmp/sim.json lower_time_s)" 0.05
# the residual measured - twin over the scenario (FILL and EXHAUST periods)
# from pamhild's own recording, which is what PlantState carries. It
# compares the sample drained at the period start (the node's answer to the
# SYNC before) with the twin after the period's step: one period of motion
# (0.5 mm per ms at the peak speed), and more when the node's answer comes
# periods late, as it does in a guest that the host starves (the residual
# monitor is off in these tests for that reason: rig_common.sh). That part
# depends on the guest's speed; what does not: the node and the twin are
# the same plant with the same commands stepped on the same periods, so each
# sample equals the twin of this or a recent period (to the TPDO's
# resolution; at rest any lag fits).
# Checked: that aligned residual (the first of the last LAG_MAX twins within
# LAG_TOL_M, else the closest; LAG_MAX: as old as a sample flagged measured
# can be), with the lags reported; the raw one is printed.
LAG_MAX=$RIG_PDO_STALE_SYNCS
LAG_TOL_M=10e-6
awk -F, -v lmax=$LAG_MAX -v tol=$LAG_TOL_M 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { n++; xm[n] = $c["x_m"]; xt[n] = xm[n] - $c["residual_x_m"]
    pm[n] = $c["pressure_MPa_gauge"]; pt[n] = pm[n] - $c["residual_pressure_MPa"]
    v = $c["valve_mode"]; if (v != 0 && v != 2) next
    sc[n] = 1; m++; if ($c["safety_state"] != 0) tripped++; if ($c["measured"] != 1) u++
    r = $c["residual_x_m"]; print (r < 0 ? -r : r) > "/tmp/res_x" }
  END {
    for (k = 1; k <= n; k++) {
      if (!sc[k]) continue
      best = -1
      for (l = 0; l <= lmax && l < k; l++) {
        d = xm[k] - xt[k - l]; if (d < 0) d = -d
        if (best < 0 || d < best) { best = d; bl = l }
        if (d <= tol) break
      }
      if (best < 0) continue
      print best > "/tmp/ares_x"
      d = pm[k] - pt[k - bl]; print (d < 0 ? -d : d) > "/tmp/ares_p"
      lag[bl]++
    }
    for (l = 0; l <= lmax; l++) g[l < 3 ? l : l < 10 ? 3 : l < 50 ? 4 : 5] += lag[l]
    printf "0: %d, 1: %d, 2: %d, 3-9: %d, 10-49: %d, 50-%d: %d\n", g[0], g[1], g[2], g[3], g[4],
      lmax, g[5] > "/tmp/lags"
    print m + 0, tripped + 0, u + 0 }' /tmp/rec.csv > /tmp/rec.sum
read m tripped unmeasured < /tmp/rec.sum
m_min=$((15 * RIG_RATE / 2)) # FILL 4 s + EXHAUST 4 s, 0.5 s of slack
if [ "$m" -lt $m_min ]; then fail "only $m scenario periods in pamhild's recording (want >= $m_min)"
else
  [ "$tripped" = 0 ] && [ "$unmeasured" = 0 ] && pass "$m scenario periods measured, none tripped" \
    || fail "scenario periods: $tripped tripped, $unmeasured not measured (of $m)"
  echo "raw residual |x meas - x twin| over $m periods: p50 $(pctl /tmp/res_x 0.5)" \
    "p99 $(pctl /tmp/res_x 0.99) max $(pctl /tmp/res_x 1) m"
  echo "periods by the lag that aligns the sample with the twin (at rest: 0): $(cat /tmp/lags)"
  ax50=$(pctl /tmp/ares_x 0.5) ax99=$(pctl /tmp/ares_x 0.99) axmax=$(pctl /tmp/ares_x 1)
  ap99=$(pctl /tmp/ares_p 0.99)
  echo "aligned residual |x meas - x twin(lag)|: p50 $ax50 p99 $ax99 max $axmax m; |p| p99 $ap99 MPa"
  awk -v a="$ax99" -v b="$axmax" 'BEGIN { exit !(a <= 0.1e-3 && b <= 1e-3) }' \
    && pass "each sample is the twin of a recent period: aligned x residual p99 <= 0.1 mm, max <= 1 mm" \
    || fail "aligned x residual too large (p99 $ax99, max $axmax m)"
  # the sensor saturates at 0 gauge where the model dips below atmosphere
  awk -v a="$ap99" 'BEGIN { exit !(a <= 0.02) }' && pass "aligned pressure residual p99 <= 0.02 MPa" \
    || fail "aligned pressure residual p99 $ap99 MPa > 0.02"
fi

stop_emu
echo "--- pamhild"; cat /tmp/hild.log
echo "--- emulator"; cat /tmp/emu.log
grep -q ' EXIT ' /tmp/emu.log || fail "emulator did not exit cleanly"
exit $RC
