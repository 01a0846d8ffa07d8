# tests/unit/pamhil-test: pamhil-test's pure modules (no DDS). Suite
# "pamhil-test". test_case_file also holds the case file's key lists to
# `pamhild --describe-config` (PAMHILD).
test('case_file',
  executable('test_case_file', 'test_case_file.c',
    dependencies : [pamhiltest_dep, cmocka_dep],
    c_args : ['-DSOURCE_ROOT="' + meson.project_source_root() + '"']),
  env : {'PAMHILD' : pamhild.full_path()}, depends : [pamhild],
  suite : ['pamhil-test', 'unit'], timeout : 60)
