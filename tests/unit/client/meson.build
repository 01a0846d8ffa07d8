# unit tests of libpamhil-client (suite "client"): its refusals and timeouts
# without a server, against the library as users link it
test_client_api = executable('test_client_api', 'test_client_api.c',
  dependencies : [pamhil_client_dep, cmocka_dep, m_dep])
test('client_api', test_client_api, suite : ['client', 'unit'], env : test_env, timeout : 60)
