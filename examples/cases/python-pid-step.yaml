# The Python PID (examples/python/pid.py, on the pamhil package) against a step
# of the arm position set point to 0.8 m, in lockstep at 1 kHz with one command
# per period: the case of pid-step.yaml with the Python controller (the same
# gains and law: the same trajectory, tests/python/test_pid_same.py).
# pamhil-test run from a build tree gives it that build's package and library
# (PYTHONPATH, PAMHIL_CLIENT_LIBRARY; docs/testing.md).
suite: python
name: pid-step-0.8
duration: 6
server: {mode: lockstep, rate: 1000}
controller:
  command: "/usr/bin/python3 {examples}/python/pid.py 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
expect:
  - settle: {value: 0.8, tolerance: 0.01, by: 1.5}
  - overshoot: {max: 0.02}
  - rms_error: {max: 0.005, from: 2, to: 6}
  - never: {signal: arm_velocity_m_s, abs_above: 3.0}
  - no_trip: {}
  - no_rejected: {}
