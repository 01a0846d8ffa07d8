# server/pamhil-test: the controller test bench (docs/testing.md). Its pure
# modules are one library that the program, the unit tests
# (tests/unit/pamhil-test) and the fuzz target (tests/fuzz/fuzz_case.c) link.
fyaml_dep = dependency('libfyaml')
jansson_dep = dependency('jansson')

pamhil_test_sources = files(
  'case.c',        # the data model: free, names
  'yaml_tree.c',   # a YAML document as a tree with positions (libfyaml events)
  'yaml_get.c',    # typed values off the tree, one-line messages
  'case_yaml.c',   # the case file: top level, server, controller; the file
  'case_yaml_timeline.c', # ... its profiles and faults
  'case_yaml_sweep.c',    # ... its sweep
  'case_yaml_expect.c',   # ... its expectations
  'case_sweep.c',  # sweep expansion, --shard
  'profile.c',     # a profile's value at a plant time
  'rec_table.c',   # pamhild's recording read back
  'expect.c',      # the expectations judged
  'expect_safety.c', # ... the safety kinds (trips, watchdog)
  'expect_verdict.c', # ... what both fill in a verdict
  'report_json.c', # the JSON report (merge reads it back)
  'report_junit.c',
  'report_file.c', # a report renamed into place whole
  'report_plot.c', # gnuplot
  'stimulus.c',    # the profiles as pamhild's --stimulus table
  'case_ini.c',    # the case as pamhild's config
)
pamhil_test_deps = [fyaml_dep, jansson_dep, pamconfig_dep, pamplant_dep, pamsafety_dep, pamhil_common_dep, m_dep]

pamhiltest_lib = static_library('pamhiltest', pamhil_test_sources,
  dependencies : pamhil_test_deps)
pamhiltest_dep = declare_dependency(link_with : pamhiltest_lib,
  include_directories : include_directories('.'),
  dependencies : pamhil_test_deps)
pamhiljudge_dep = pamhiltest_dep

# the runner: workers, pamhild per case, the controller, DDS
pamhil_test_exe = executable('pamhil-test', 'main.c', 'run_case.c',
  dependencies : [pamhiltest_dep, pamhil_client_dep, pamhil_common_dep, pamsecurity_dep],
  install : true)
