# server/pamhil-test: the controller test bench (docs/testing.md). Its pure
# modules (case files, ...) are one library that the program, the unit tests
# (tests/unit/pamhil-test) and the fuzz target (tests/fuzz/fuzz_case.c) link.
fyaml_dep = dependency('libfyaml')

pamhil_test_sources = files(
  'case.c',        # the data model: free, names
  'yaml_tree.c',   # a YAML document as a tree with positions (libfyaml events)
  'yaml_get.c',    # typed values off the tree, one-line messages
  'case_yaml.c',   # the case file: top level, server, controller; the file
  'case_yaml_timeline.c', # ... its profiles and faults
  'case_yaml_sweep.c',    # ... its sweep
  'case_yaml_expect.c',   # ... its expectations
  'case_sweep.c',  # sweep expansion, --shard
)
pamhil_test_deps = [fyaml_dep, pamplant_dep, pamsafety_dep, pamhil_common_dep, m_dep]

pamhiltest_lib = static_library('pamhiltest', pamhil_test_sources,
  dependencies : pamhil_test_deps)
pamhiltest_dep = declare_dependency(link_with : pamhiltest_lib,
  include_directories : include_directories('.'),
  dependencies : pamhil_test_deps)
