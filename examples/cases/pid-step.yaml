# The PID controller (examples/pamhil-pid.c) against a step of the arm
# position set point to 0.8 m, in lockstep at 1 kHz with one command per period.
suite: pid
name: step-0.8
duration: 6
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
expect:
  - settle: {value: 0.8, tolerance: 0.01, by: 1.5}
  - overshoot: {max: 0.02}
  - rms_error: {max: 0.005, from: 2, to: 6}
  - never: {signal: arm_velocity_m_s, abs_above: 3.0}
  - no_trip: {}
  - no_rejected: {}
