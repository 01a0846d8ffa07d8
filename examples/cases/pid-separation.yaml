# The load separates at 3 s while the PID holds 0.8 m: the safety layer trips
# load_separation within one period (1 ms at 1 kHz) and the damper keeps the
# arm's speed below the over-speed bound.
suite: pid
name: load-separation
duration: 5
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
faults:
  - {at: 3.0, kind: separate}
expect:
  - trip: {cause: load_separation, within_ms: 1}
  - {name: speed-bounded, peak: {signal: arm_velocity_m_s, abs: true, from: 3, max: 3.0}}
  - {name: no-trip-before, no_trip: {to: 2.999}}
