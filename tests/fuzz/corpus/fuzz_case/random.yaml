name: rnd
seed: 7
duration: 2
server:
  mode: sim
  plant: {m_M: 10, inertia: lever}
controller:
  command: |
    ctl --rate {rate} \
        --out {out}
reference:
  - {at: 0, table: [[0, 0.1], [1, 0.2]]}
sweep:
  random: {draws: 20, params: {m_M: [7, 13], h: [700, 1300], p_S: [0.4, 0.6]}}
expect:
  - rms_error: {max: 0.02, from: 0.5}
  - never: {abs_above: 2}
