# server/pamhil-test: the controller test bench (docs/testing.md). The judge
# and its reports: profiles, the recording read back, the expectations, the
# JSON / JUnit reports and the plot. No DDS.
jansson_dep = dependency('jansson')

pamhil_judge_sources = files('profile.c', 'rec_table.c', 'expect.c', 'expect_safety.c', 'report_json.c',
  'report_junit.c', 'report_plot.c')
# expect_kind_name, verdict_status_name, case_result_free (also in the
# parser's case.c: one copy stays)
pamhil_judge_names = files('names.c')

# pamhil.h for the FAULT_* / SAFETY_* / CAUSE_* numbers only; libpamsafety
# for the cause names
pamhiljudge_lib = static_library('pamhiljudge', pamhil_judge_sources, pamhil_judge_names,
  dependencies : [pamhil_idl_dep, pamsafety_dep, jansson_dep, m_dep])
pamhiljudge_dep = declare_dependency(link_with : pamhiljudge_lib,
  include_directories : include_directories('.'),
  dependencies : [pamhil_idl_dep, pamsafety_dep, jansson_dep, m_dep])
