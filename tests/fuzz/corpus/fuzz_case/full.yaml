name: full-case
suite: suite.A
seed: 42
duration: 10
timeout: 30.5
server:
  mode: sim
  rate: 500
  plant: {m: 25, inertia: lever, p_S: "0.5", muscle: DMSP-20, n: 1.4}
  safety: {watchdog_timeout_s: 0.2, actions.watchdog: "damper,hold", enabled: false,
           safe_valve: "prop:-0.5"}
  config: {state_decimation: 2, operator_force_max_N: 300, damper_always_on: true}
  initial: {x: 0.1, pressure_MPa_gauge: 0.3}
controller:
  command: "ctl --rig {rig_id} --domain {domain} --rate {rate} --t {duration} --seed {seed} --out {out} ${HOME}"
  rate: 250
  stop_at: 9
reference:
  - {at: 0, hold: 0.5}
  - {at: 1, ramp: {to: 0.7, duration: 0.5}}
  - {at: 2, sine: {offset: 0.6, amplitude: -0.1, frequency: 2, phase: 1.5}}
  - {at: 3, table: [[3, 0.6], [4, 0.8], [5.5, 0.2]]}
reference_velocity: true
operator_force:
  - {at: 0.5, hold: -250}
faults:
  - {at: 1, kind: separate}
  - {at: 1, kind: load, value: 12.5}
  - {at: 2, kind: sensor-bias, channel: pressure, value: -0.02}
  - {at: 2.5, kind: sensor-stuck, channel: position}
  - {at: 3, kind: sensor-noise, channel: position, value: 0.001}
  - {at: 4, kind: valve-stuck}
  - {at: 5, kind: leak, value: 1e-5}
  - {at: 6, kind: clear}
expect:
  - settle: {signal: x_m, value: 0.8, tolerance: 0.01, by: 2}
  - overshoot: {max: 0.05, target: 0.7, from: 1, to: 2}
  - rms_error: {max: 0.02}
  - never: {signal: arm_velocity_m_s, above: 2, below: -2, abs_above: 2.5, from: 0, to: 10}
  - trip: {cause: overspeed, within_ms: 5, fault: 1}
  - no_trip: {from: 0, to: 0.9}
  - no_rejected: {}
  - watchdog: {slack_ms: 3}
  - value: {signal: load_kg, at: 3.5, min: 34.9, max: 35.1}
  - peak: {signal: tracking_error_m, abs: true, from: 3, to: 4, max: 3.0}
  - {name: holds-high, settle: {tolerance: 0.02, by: 1.5}}
  - settle: {tolerance: 0.1, by: 9}
  - no_trip:
