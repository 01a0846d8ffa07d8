# tests/integration/ctl: pamctl and the example controllers, alone
# (arguments, names, JSON, control laws) and against pamhild over DDS on
# loopback. Each server test has a DDS domain of its own (20..39), so the
# tests may run side by side; CYCLONEDDS_URI comes from test_env.
ctl_units = executable('test_ctl_units', 'test_ctl_units.c',
  dependencies : [pamctl_core_dep, pamhild_parts_dep, cmocka_dep])
test('ctl_units', ctl_units, env : test_env, suite : ['integration', 'ctl'])

ctl_laws = executable('test_ctl_laws', 'test_ctl_laws.c',
  dependencies : [example_laws_dep, example_client_dep, cmocka_dep])
test('ctl_laws', ctl_laws, env : test_env, suite : ['integration', 'ctl'])

ctl_python = find_program('python3')
ctl_exes = ['--pamctl', pamctl_exe, '--pamhild', pamhild, '--pamsim', pamsim_exe,
            '--bangbang', pamhil_bangbang_exe, '--pid', pamhil_pid_exe]
ctl_depends = [pamctl_exe, pamhild, pamsim_exe, pamhil_bangbang_exe, pamhil_pid_exe]
ctl_env = environment()
ctl_env.set('CYCLONEDDS_URI', cyclone_uri)
ctl_env.set('PYTHONPATH', meson.current_source_dir())
ctl_env.set('PYTHONDONTWRITEBYTECODE', '1')

# [name, script, domain, mode]
foreach t : [
    ['ctl_cli', 'test_ctl_cli.py', 20, 'none'],
    ['ctl_status', 'test_ctl_status.py', 21, 'sim'],
    ['ctl_lift_lower_sim', 'test_ctl_lift_lower.py', 22, 'sim'],
    ['ctl_lift_lower_lockstep', 'test_ctl_lift_lower.py', 23, 'lockstep'],
    ['ctl_separation_sim', 'test_ctl_separation.py', 24, 'sim'],
    ['ctl_separation_lockstep', 'test_ctl_separation.py', 25, 'lockstep'],
    ['ctl_examples_sim', 'test_ctl_examples.py', 26, 'sim'],
    ['ctl_examples_lockstep', 'test_ctl_examples.py', 27, 'lockstep'],
    ['ctl_safety_history', 'test_ctl_safety_history.py', 37, 'sim'],
    ['golden_lockstep', 'test_golden_lockstep.py', 28, 'lockstep'],
    ['ctl_oneshot_sim', 'test_ctl_oneshot.py', 38, 'sim'],
    ['ctl_oneshot_lockstep', 'test_ctl_oneshot.py', 39, 'lockstep'],
  ]
  test(t[0], ctl_python,
    args : [files(t[1]), '--domain', t[2].to_string(), '--mode', t[3]] + ctl_exes,
    env : ctl_env, depends : ctl_depends,
    suite : ['integration', 'ctl'], timeout : 300)
endforeach
