# unit tests of pamhild's comms and publisher logic (suite "pamhild"): the
# validation step of every input topic, the lockstep step gate, and what the
# publisher makes of the RT thread's messages, the black box, RECORD_START's
# file name rule; no DDS traffic
foreach t : ['validate_step', 'step_gate', 'publisher', 'blackbox', 'record_name']
  exe = executable('test_' + t, 'test_' + t + '.c',
    dependencies : [pamhild_parts_dep, cmocka_dep, thread_dep, m_dep])
  test(t, exe, suite : ['pamhild', 'unit'], env : test_env, timeout : 60)
endforeach
