# The load separates at 3 s while the PID holds 0.8 m: the safety layer trips
# load_separation within one period (1 ms at 1 kHz) and the damper keeps the
# arm below its upper position bound (arm_max: K x_max + 0.05 m = 1.8 m).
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
  - {name: arm-below-its-bound, peak: {signal: arm_position_m, from: 3, max: 1.8}}
  - {name: no-trip-before, no_trip: {to: 2.999}}
