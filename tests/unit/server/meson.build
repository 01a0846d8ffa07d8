# unit tests of pamhild's pieces (suite "server")
foreach t : ['spsc_ring', 'timing_hist', 'validate', 'config', 'hil_core', 'hil_core_separation',
           'backends', 'rt_plan', 'rt_loop', 'stimulus', 'noise']
  exe = executable('test_' + t, 'test_' + t + '.c',
    dependencies : [pamhild_parts_dep, cmocka_dep, thread_dep, m_dep])
  test(t, exe, suite : ['server', 'unit'], timeout : 60)
endforeach

test('pamsim_safety', find_program('python3'), args : [files('test_pamsim_safety.py')],
  env : test_env, depends : [pamsim_exe], suite : ['server', 'safety'], timeout : 120)
