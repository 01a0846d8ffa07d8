# The PID controller following a moving reference: a ramp down, a sine, a
# table, with velocity feed-forward; the controller's own set point argument
# is only the default.
suite: pid
name: track-ramp-sine
duration: 10
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.5 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
  - {at: 2, ramp: {to: 0.5, duration: 1.5}}
  - {at: 4, sine: {offset: 0.6, amplitude: 0.1, frequency: 0.5, phase: 0}}
  - {at: 8, table: [[8, 0.6], [9, 0.7], [10, 0.7]]}
reference_velocity: true
expect:
  - {name: holds-first-step, value: {signal: tracking_error_m, at: 1.9, min: -0.01, max: 0.01}}
  - {name: follows-ramp, value: {signal: tracking_error_m, at: 3.4, min: -0.05, max: 0.05}}
  - {name: follows-sine, rms_error: {max: 0.02, from: 5, to: 8}}
  - {name: ends-on-table, settle: {value: 0.7, tolerance: 0.01, by: 9.8}}
  - no_trip: {}
