# the checks of --security DIR/NAME on keys pamhil-keys makes at test time
# (docs/security.md); no DDS traffic
test_security_exe = executable('test_security', 'test_security.c',
  dependencies : [pamsecurity_dep, cmocka_dep])
test('security', test_security_exe, args : [pamhil_keys],
  suite : ['security', 'unit'], timeout : 120)
