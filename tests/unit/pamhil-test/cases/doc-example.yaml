name: pid-step-0.8            # default: the file's stem
suite: pid                    # JUnit testsuite; default: the file's stem
seed: 7                       # sweep draws and sensor noise; default 1
duration: 10.0                # plant time [s], (0, 3600]
timeout: 120                  # wall-clock bound of the case [s]; default max(60, 20 * duration)
server:
  mode: lockstep              # lockstep (default) | sim
  rate: 1000                  # Hz, [100, 10000]; default 1000
  plant: {m: 30, h: 1000}     # any `pamsim params` name and value (as pamhild's [plant])
  safety: {watchdog_timeout_s: 0.1}   # any [safety] key of `pamhild --describe-config`
  config: {state_decimation: 1}       # further [server] keys
  initial: {x: 0.0, pressure_MPa_gauge: 0.0}   # initial state (default: at rest, p = p_A)
controller:
  command: "build/examples/pamhil-pid 0.0 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
  rate: 1000                  # what {rate} becomes; default the server's rate
  stop_at: 3.0                # plant time at which the runner SIGKILLs the controller
reference:                    # the arm position set point X_M [m], published on `Reference`
  - {at: 0.0, hold: 0.8}
  - {at: 3.0, ramp: {to: 0.4, duration: 1.0}}
  - {at: 5.0, sine: {offset: 0.6, amplitude: 0.1, frequency: 0.5, phase: 0}}
  - {at: 8.0, table: [[8.0, 0.6], [9.0, 0.7]]}
reference_velocity: true      # also publish the profile's derivative as feed-forward
operator_force:               # N, up positive; same segment forms as reference
  - {at: 2.0, hold: 20}
faults:
  - {at: 3.0, kind: load, value: 5}
  - {at: 4.0, kind: sensor-bias, channel: position, value: 0.004}
  - {at: 4.5, kind: sensor-noise, channel: pressure, value: 0.002}
sweep:
  grid: {m: [20, 30, 40], h: [800, 1200]}          # every combination, one case each
  # or: random: {draws: 20, params: {m_M: [7, 13], h: [700, 1300]}}
expect:
  - settle: {value: 0.8, tolerance: 0.01, by: 2.0}
  - overshoot: {max: 0.05}
  - rms_error: {max: 0.02, from: 1.0, to: 3.0}
  - never: {signal: arm_velocity_m_s, abs_above: 2.5}
  - trip: {cause: load_separation, within_ms: 1}
  - no_trip: {}
  - no_rejected: {}
  - watchdog: {}
  - value: {signal: load_kg, at: 3.5, min: 34.9, max: 35.1}
  - peak: {signal: arm_velocity_m_s, abs: true, from: 3, to: 4, max: 3.0}
  - {name: holds-high, settle: {value: 0.8, tolerance: 0.02, by: 1.5}}
