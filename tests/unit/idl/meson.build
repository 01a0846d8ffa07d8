# unit tests of idl/ (suite "idl"): the generated type and enum tables
# against idlc's types and safety/'s numbers
test('idl_types',
  executable('test_idl_types', 'test_idl_types.c',
    dependencies : [pamhil_contract_dep, pamsafety_dep, cmocka_dep]),
  suite : ['idl', 'unit'], env : test_env, timeout : 60)
test('idl_text',
  executable('test_idl_text', 'test_text.c', dependencies : [pamhil_contract_dep, cmocka_dep]),
  suite : ['idl', 'unit'], env : test_env, timeout : 60)
# docs/topics.md's tables against the contract's one table
print_tables = executable('print_tables', 'print_tables.c', dependencies : [pamhil_contract_dep])
test('topics_doc', python3_sys,
  args : [files('test_topics_doc.py'), print_tables, meson.project_source_root() / 'docs' / 'topics.md'],
  suite : ['idl', 'unit'], timeout : 60)
