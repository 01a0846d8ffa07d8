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

# unit tests of pamhil-test's judge and reports (suite "pamhil-test"); no DDS
foreach t : ['profile', 'expect', 'report_json']
  exe = executable('test_' + t, 'test_' + t + '.c', 'synthetic_results.c',
    dependencies : [pamhiljudge_dep, cmocka_dep])
  test(t, exe, suite : ['pamhil-test', 'unit'], timeout : 60)
endforeach

# rows written by the recording's own writer (idl/pamhil_recording.c)
test_rec_table = executable('test_rec_table', 'test_rec_table.c',
  dependencies : [pamhiljudge_dep, pamhil_common_dep, cmocka_dep])
test('rec_table', test_rec_table, suite : ['pamhil-test', 'unit'], timeout : 60)

if gnuplot.found()
  test_report_plot = executable('test_report_plot', 'test_report_plot.c',
    dependencies : [pamhiljudge_dep, cmocka_dep])
  test('report_plot', test_report_plot, suite : ['pamhil-test', 'unit'], timeout : 120)
endif

# the JUnit file as a real consumer reads it: junitparser is Debian's
# python3-junitparser, so Debian's interpreter runs it
report_selftest = executable('report_selftest', 'report_selftest.c', 'synthetic_results.c',
  dependencies : [pamhiljudge_dep])
test('junit_consumer', find_program('/usr/bin/python3', 'python3'),
  args : [files('test_junit_consumer.py'), report_selftest],
  suite : ['pamhil-test', 'unit'], timeout : 60)

# `pamhil-test check` refuses pamhild's bad values at the YAML's FILE:LINE:COLUMN
test('check_schema', find_program('/usr/bin/python3', 'python3'),
  args : [files('test_check_schema.py'), pamhil_test_exe],
  suite : ['pamhil-test', 'unit'], timeout : 60)
