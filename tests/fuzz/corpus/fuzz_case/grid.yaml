suite: grid
duration: 3
server: {rate: 2000, config: {operator_force_max_N: 500}}
controller: {attach: true, rate: 500}
operator_force:
  - {at: 0, ramp: {to: 400, duration: 1}}
  - {at: 1.5, sine: {offset: 0, amplitude: 300, frequency: 5, phase: 0.3}}
faults:
  - {at: 1, kind: sensor-noise, channel: pressure, value: 0.001}
  - {at: 2, kind: leak, value: 1e-5}
sweep:
  grid: {K: [4, 5], alpha0: [20, 25.5], max_contraction: [0.2]}
expect:
  - trip: {cause: pressure_limit, within_ms: 10, fault: 1}
  - value: {signal: pressure_MPa_gauge, at: 2.5, max: 0.7}
