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

# meson compile -C build bench-rec-table: pamhil-test's reader on 10^6 rows
bench_rec_table_exe = executable('bench_rec_table', 'bench_rec_table.c',
  dependencies : [pamhiljudge_dep, pamhil_common_dep],
  build_by_default : false)
run_target('bench-rec-table', command : [bench_rec_table_exe])

# pamhil-test's throughput: 100 lockstep cases with -j 2 (docs/benchmarks.md)
run_target('bench-cases', command : ['sh', '-c',
  'CYCLONEDDS_URI=file://@0@/tests/cyclonedds-loopback.xml "$1" run -j 2 --domain-base 190 --out "$2" --json "$2/report.json" "$3" | tail -1'.format(meson.project_source_root()),
  'bench-cases', pamhil_test_exe, meson.current_build_dir() / 'bench-cases', files('sweep-100.yaml')],
  depends : [pamhil_pid_exe])

# meson compile -C build bench-lockstep: lockstep round trip and real-time
# factor of examples/pamhil-pid against ddsperf ping-pong in the same run
run_target('bench-lockstep',
  command : [find_program('python3'), files('bench_lockstep.py'), '--build', meson.project_build_root()],
  depends : [pamhild, pamhil_pid_exe])

# meson compile -C build bench-security: lockstep round trip, wake-up p99 and
# discovery secured over unsecured in the same run (docs/benchmarks.md)
run_target('bench-security',
  command : [find_program('python3'), files('bench_security.py'), '--build', meson.project_build_root()],
  depends : [pamhild, pamhil_pid_exe, pamctl_exe, pamhil_testclient])

# meson compile -C build bench-client: the installed-style lockstep PID on
# libpamhil-client (real-time factor, step round trip) against ddsperf's
# round trip in the same run (docs/benchmarks.md, docs/client.md)
run_target('bench-client',
  command : [find_program('python3'), files('bench_client.py'), '--build', meson.project_build_root(),
             '--meson', find_program('meson').full_path()],
  depends : [pamhild, pamhil_client_lib, pamhil_pid_exe])
