# tests/unit/pamhil-test: pamhil-test's pure modules (no DDS). Suite
# "pamhil-test". test_case_file also holds the case file's key lists to
# `pamhild --describe-config` (PAMHILD).
test('case_file',
  executable('test_case_file', 'test_case_file.c',
    dependencies : [pamhiltest_dep, cmocka_dep],
    c_args : ['-DSOURCE_ROOT="' + meson.project_source_root() + '"']),
  env : {'PAMHILD' : pamhild.full_path()}, depends : [pamhild],
  suite : ['pamhil-test', 'unit'], timeout : 60)

# every allocation of the parser failing in turn (run it under valgrind or
# ASan for the leaks: meson test --wrap='valgrind --leak-check=full --error-exitcode=9')
test('case_oom',
  executable('test_case_oom', 'test_case_oom.c',
    dependencies : [pamhiltest_dep],
    link_args : ['-Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=strdup']),
  suite : ['pamhil-test', 'unit'], timeout : 120)
