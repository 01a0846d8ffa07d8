# tests/unit/config: libpamconfig (server/config), suite "config": the schema
# of every key and docs/server.md's key table held to it.
test('config_schema',
  executable('test_config_schema', 'test_config_schema.c',
    dependencies : [pamconfig_dep, cmocka_dep, m_dep]),
  suite : ['config', 'unit'], timeout : 60)

# docs/server.md's configuration table is the listing's (print it with
# `build/tests/unit/config/config_docs_table --print`)
config_docs_table = executable('config_docs_table', 'config_docs_table.c',
  dependencies : [pamconfig_dep])
test('config_docs_table', config_docs_table,
  args : [meson.project_source_root() / 'docs' / 'server.md'],
  suite : ['config', 'unit'], timeout : 60)
