# unit tests of pamhil-bridge's pieces (suite "bridge"; no DDS traffic)
foreach t : ['bridge_codec', 'bridge_sendq', 'bridge_proto']
  exe = executable('test_' + t, 'test_' + t + '.c',
    dependencies : [bridge_parts_dep, cmocka_dep])
  test(t, exe, suite : ['bridge', 'unit'], timeout : 60)
endforeach
