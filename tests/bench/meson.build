# tests/bench: benchmarks (not tests: they measure, they assert nothing).
# meson compile -C build-plant bench-plant
bench_plant_exe = executable('bench_plant', 'bench_plant.c',
  dependencies : [pamplant_dep],
  c_args : ['-O2'],
  build_by_default : false)
run_target('bench-plant', command : [bench_plant_exe])

# meson compile -C build bench-rec-table: pamhil-test's reader on 10^6 rows
bench_rec_table_exe = executable('bench_rec_table', 'bench_rec_table.c',
  dependencies : [pamhiljudge_dep, pamhil_common_dep],
  build_by_default : false)
run_target('bench-rec-table', command : [bench_rec_table_exe])
