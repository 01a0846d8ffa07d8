# tests/bench: benchmarks (not tests: they measure, they assert nothing).
# meson compile -C build-plant bench-plant
bench_plant_exe = executable('bench_plant', 'bench_plant.c',
  dependencies : [pamplant_dep],
  c_args : ['-O2'],
  build_by_default : false)
run_target('bench-plant', command : [bench_plant_exe])
