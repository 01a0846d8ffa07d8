# Seeded Gaussian noise on both sensors from 1 s (position sigma 0.2 mm,
# pressure sigma 2 kPa): the PID still holds 0.8 m; the same seed gives the
# same noise in every run.
suite: pid
name: sensor-noise
seed: 42
duration: 5
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
faults:
  - {at: 1.0, kind: sensor-noise, channel: position, value: 0.0002}
  - {at: 1.0, kind: sensor-noise, channel: pressure, value: 0.002}
expect:
  - rms_error: {max: 0.01, from: 2, to: 5}
  - no_trip: {}
