# The load separates under the bang-bang controller.
suite: bangbang
name: load-separation
duration: 5
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-bangbang 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
faults:
  - {at: 3.0, kind: separate}
expect:
  - trip: {cause: load_separation, within_ms: 1}
  - {name: arm-below-its-bound, peak: {signal: arm_position_m, from: 3, max: 1.8}}
