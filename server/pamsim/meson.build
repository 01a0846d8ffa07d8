# server/pamsim: the offline command (scenarios, tables, plots, fit) and the
# scenario runner it is built on, a small library so that tests and later
# scenarios (e.g. separation-triggered with the safety layer) reuse it.
pamsim_scenario_lib = static_library('pamsim_scenario', 'scenario.c',
  dependencies : [pamplant_dep])
pamsim_scenario_dep = declare_dependency(
  link_with : pamsim_scenario_lib,
  include_directories : include_directories('.'),
  dependencies : [pamplant_dep])
pamsim_exe = executable('pamsim', 'pamsim.c', 'cli.c', 'dynamic.c', 'figures.c',
  'cmd_scenario.c', 'cmd_statics.c', 'cmd_paper.c', 'csvin.c', 'recin.c', 'ident.c', 'ident_replay.c', 'ident_lsq.c', 'ident_analysis.c', 'ident_stats.c', 'cmd_identify.c', 'plot.c', 'safety_run.c',
  dependencies : [pamsim_scenario_dep, hil_core_dep, pamhil_contract_dep],
  install : true)
