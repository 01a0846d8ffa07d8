# tests/bench: benchmarks (not tests: they measure, they assert nothing).
# meson compile -C build-plant bench-plant
bench_plant_exe = executable('bench_plant', 'bench_plant.c',
  dependencies : [pamplant_dep],
  c_args : ['-O2'],
  build_by_default : false)
run_target('bench-plant', command : [bench_plant_exe])

# the recorder's CPU per period, CSV against MCAP (tests/bench/bench_mcap.py runs it)
bench_recorder_exe = executable('bench_recorder', 'bench_recorder.c',
  dependencies : [pammcap_dep, pamhil_common_dep, pamhild_parts_dep],
  build_by_default : true)
