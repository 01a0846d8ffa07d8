# unit tests of libpammcap (suite "mcap"): the writer's records read back by a
# parser of the specification's tables, and the JSON of the recorded types
mcap_jansson_dep = dependency('jansson')
test_mcap_writer = executable('test_mcap_writer', 'test_mcap_writer.c',
  dependencies : [pammcap_dep, cmocka_dep])
test('mcap_writer', test_mcap_writer, suite : ['mcap', 'unit'], env : test_env, timeout : 60)
test_pamhil_json = executable('test_pamhil_json', 'test_pamhil_json.c',
  dependencies : [pamhil_json_dep, cmocka_dep, mcap_jansson_dep, m_dep])
test('pamhil_json', test_pamhil_json, suite : ['mcap', 'unit'], env : test_env, timeout : 60)
