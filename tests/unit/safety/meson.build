# tests/unit/safety: libpamsafety's monitors on hand-made trajectories, its
# configuration, and allocation-freedom. Suite "safety".
safety_synthetic = files('synthetic.c')

test('safety_monitors',
  executable('test_safety_monitors', 'test_safety_monitors.c', safety_synthetic,
    dependencies : [pamsafety_dep, cmocka_dep, m_dep]),
  suite : 'safety', env : test_env)

# only the plant's header (valve numbers), not its library
pamplant_headers_dep = pamplant_dep.partial_dependency(includes : true, compile_args : true)
test('safety_config',
  executable('test_safety_config', 'test_safety_config.c',
    dependencies : [pamsafety_dep, pamplant_headers_dep, cmocka_dep, m_dep]),
  suite : 'safety', env : test_env)

test('safety_alloc',
  executable('test_safety_alloc', 'test_safety_alloc.c', safety_synthetic,
    dependencies : [pamsafety_dep, m_dep]),
  suite : 'safety', env : test_env)

# The safety layer closed around the real plant, as pamhild runs it. Built
# only once libpamplant is real (the stub defines no pamplant_lib).
if is_variable('pamplant_lib')
  test('safety_plant_loop',
    executable('test_safety_plant_loop', 'test_safety_plant_loop.c', 'plant_loop.c',
      dependencies : [pamsafety_dep, pamplant_dep, cmocka_dep, m_dep]),
    suite : 'safety', env : test_env, timeout : 120)
endif
