# integration tests: pamhild and clients over DDS on loopback. Each test has a
# DDS domain of its own so that tests may run side by side.
pamhil_testclient = executable('pamhil_testclient', 'pamhil_testclient.c',
  dependencies : [pamhil_common_dep, pamsecurity_dep])
alloc_probe = shared_library('pamhil_alloc_probe', 'alloc_probe.c',
  c_args : ['-fno-builtin'])
startup_hook = shared_library('pamhil_startup_hook', 'startup_hook.c')

python3 = find_program('python3')
integration_deps = [pamhild, pamhil_testclient, alloc_probe, startup_hook, pamctl_exe, pamsim_exe,
                    pamhil_pid_exe]
foreach t : [['sigterm', 11], ['bad_samples', 12], ['lockstep_repro', 13],
             ['rt_alloc', 14], ['rt_syscalls', 15], ['safety_dds', 16],
             ['startup_failures', 65], ['step_replies', 66], ['superseded_flood', 67],
             ['rigs_apart', 68], ['stimulus_reference', 17], ['sensor_noise', 18],
             ['mcap_record', 180], ['record_confined', 205], ['identify', 161]]
  test(t[0], python3,
    args : [files('test_' + t[0] + '.py'), t[1].to_string()],
    env : test_env, depends : integration_deps,
    suite : ['integration'], timeout : 300, is_parallel : false)
endforeach

subdir('ctl')

# DDS Security end to end (docs/security.md): domains 200 and 201
test('security_dds', python3, args : [files('test_security.py'), '200'],
  env : test_env, depends : integration_deps + [pamhil_test_exe, pamhil_bridge_exe],
  suite : ['integration', 'security'], timeout : 600, is_parallel : false)

# pamhil-test end to end on examples/cases (docs/testing.md). Debian's python3
# (its python3-junitparser is the JUnit consumer). Each takes DOMAIN_BASE and
# DOMAIN_BASE + 1 (-j 2).
debian_python3 = find_program('/usr/bin/python3', 'python3')
foreach t : [['examples', 220], ['fails', 223], ['junit', 225], ['repro', 227], ['shard', 229], ['attach', 231]]
  test('bench_' + t[0], debian_python3,
    args : [files('bench/test_bench.py'), t[0], t[1].to_string()],
    env : test_env, depends : integration_deps + [pamhil_test_exe, pamhil_bangbang_exe],
    suite : ['integration', 'bench-cases'], timeout : 900, is_parallel : false)
endforeach

# pamhil-bridge with the npm clients of tests/js (Foxglove client, puppeteer-core)
bridge_test_deps = [pamhild, pamctl_exe, pamhil_pid_exe, pamhil_bridge_exe]
if npm.found()
  bridge_test_deps += console_files
endif
foreach t : [['bridge_foxglove', 74], ['bridge_bad_clients', 75], ['bridge_console', 76]]
  test(t[0], python3,
    args : [files('test_' + t[0] + '.py'), t[1].to_string()],
    env : test_env, depends : bridge_test_deps,
    suite : ['integration', 'bridge'], timeout : 600, is_parallel : false)
endforeach
