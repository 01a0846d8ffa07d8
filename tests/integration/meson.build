# integration tests: pamhild and clients over DDS on loopback. Each test has a
# DDS domain of its own so that tests may run side by side.
pamhil_testclient = executable('pamhil_testclient', 'pamhil_testclient.c',
  dependencies : [pamhil_common_dep])
alloc_probe = shared_library('pamhil_alloc_probe', 'alloc_probe.c',
  c_args : ['-fno-builtin'])
startup_hook = shared_library('pamhil_startup_hook', 'startup_hook.c')

python3 = find_program('python3')
integration_deps = [pamhild, pamhil_testclient, alloc_probe, startup_hook, pamctl_exe, pamsim_exe,
                    pamhil_pid_exe]
foreach t : [['sigterm', 11], ['bad_samples', 12], ['lockstep_repro', 13],
             ['rt_alloc', 14], ['rt_syscalls', 15], ['safety_dds', 16],
             ['startup_failures', 65], ['step_replies', 66], ['superseded_flood', 67],
             ['rigs_apart', 68], ['mcap_record', 180]]
  test(t[0], python3,
    args : [files('test_' + t[0] + '.py'), t[1].to_string()],
    env : test_env, depends : integration_deps,
    suite : ['integration'], timeout : 300, is_parallel : false)
endforeach

subdir('ctl')
