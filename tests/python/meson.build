# tests/python: the pamhil package (python/pamhil, docs/python.md), suite
# "python": the package alone (layout against <pamhil/client.h>, constants,
# options, no server), against pamhild (lockstep and sim), and the Python
# PID against the C PID in the same pamhil-test case. Debian's python3, the
# build tree's copy of the package and the built library. DDS domains 110..115.
python_test_env = environment()
python_test_env.set('CYCLONEDDS_URI', cyclone_uri)
python_test_env.set('PAMHIL_BUILD_ROOT', meson.project_build_root())
python_test_env.set('PAMHIL_SOURCE_ROOT', meson.project_source_root())
python_test_env.set('PYTHONPATH', meson.project_build_root() / 'python')
python_test_env.set('PAMHIL_CLIENT_LIBRARY', pamhil_client_lib.full_path())
python_test_env.set('CC', cc.cmd_array()[0])
python_test_deps = [pamhil_client_lib, pamhild, pamhil_pid_exe, pamhil_test_exe]

test('python_package', python3_debian,
  args : [files('test_package.py'), '110'],
  env : python_test_env, depends : python_test_deps,
  suite : ['python'], timeout : 120)
test('python_client', python3_debian,
  args : [files('test_client.py'), '114'],
  env : python_test_env, depends : python_test_deps,
  suite : ['python', 'integration'], timeout : 300, is_parallel : false)
test('python_pid_same', python3_debian,
  args : [files('test_pid_same.py'), '112'],
  env : python_test_env, depends : python_test_deps,
  suite : ['python', 'integration'], timeout : 900, is_parallel : false)
test('python_installed', python3_debian,
  args : [files('test_installed.py'), '111', find_program('meson').full_path()],
  env : python_test_env, depends : python_test_deps,
  suite : ['python', 'integration'], timeout : 600, is_parallel : false)

# meson compile -C build bench-python: the Python PID in lockstep at 1 kHz,
# one command a period, beside the C PID in the same run (docs/benchmarks.md)
run_target('bench-python',
  command : [python3_debian, files('bench_python.py'), '--build', meson.project_build_root()],
  depends : python_test_deps)
