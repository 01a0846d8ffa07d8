# tests/bench: benchmarks (not tests: they measure, they assert nothing).
# meson compile -C build-plant bench-plant
bench_plant_exe = executable('bench_plant', 'bench_plant.c',
  dependencies : [pamplant_dep],
  c_args : ['-O2'],
  build_by_default : false)
run_target('bench-plant', command : [bench_plant_exe])

# meson compile -C build bench-lockstep: lockstep round trip and real-time
# factor of examples/pamhil-pid against ddsperf ping-pong in the same run
run_target('bench-lockstep',
  command : [find_program('python3'), files('bench_lockstep.py'), '--build', meson.project_build_root()],
  depends : [pamhild, pamhil_pid_exe])
