# tests/unit/plant: the plant against the paper's numbers (the "paper"
# reading of model-notes.md), the integrator, allocation-freedom, parameter
# validation, statics, fit, headline figures, and pamsim's command line.
# Suite: plant (meson test -C build-plant --suite plant).
plant_test_deps = [pamplant_dep, pamsim_scenario_dep, cmocka_dep]

foreach t : ['test_paper', 'test_integrator', 'test_model', 'test_params', 'test_root1d',
             'test_statics_fit', 'test_headline']
  exe = executable(t, t + '.c', dependencies : plant_test_deps)
  test(t, exe, suite : 'plant', env : test_env, timeout : 120)
endforeach

# Plain C (no cmocka) so that nothing but the plant allocates in the window.
test_alloc_exe = executable('test_alloc', 'test_alloc.c', dependencies : [pamplant_dep])
test('test_alloc', test_alloc_exe, suite : 'plant', env : test_env)

python3 = find_program('python3')
test('test_pamsim_cli', python3,
  args : [files('test_pamsim_cli.py'), pamsim_exe],
  suite : 'plant', env : test_env, timeout : 120)

# the plant stays finite for every valid configuration: seeded random runs
# (the seed is printed; `test_robust --seed S --run K --verbose` replays one)
test_robust_exe = executable('test_robust', 'test_robust.c', dependencies : [pamplant_dep])
test('test_robust', test_robust_exe, suite : 'plant', env : test_env, timeout : 120)
