# server/pamctl: the command-line client of pamhild (DDS topics only).
# pamctl_core holds everything but main() so the tests can link its pieces.
pamctl_core_lib = static_library('pamctl_core',
  'pamctl_args.c',
  'pamctl_names.c',
  'pamctl_json.c',
  'pamctl_session.c',
  'pamctl_client.c',    # the one-shot verbs' session: libpamhil-client
  'pamctl_stream.c',    # every PlantState by subscription (watch, record FILE.csv)
  'pamctl_drive.c',
  'pamctl_verbs.c',     # the one-shot commands
  'pamctl_disturb.c',   # disturb: its kinds table, parser and help
  'pamctl_observe.c',   # status, watch, record
  'pamctl_mcap.c',      # record FILE.mcap
  'pamctl_scenario.c',
  'pamctl_excite.c',
  dependencies : [pamhil_client_dep, pamhil_common_dep, pamsecurity_dep, pammcap_dep, pamplant_dep, pamsafety_dep, m_dep])
pamctl_core_dep = declare_dependency(link_with : pamctl_core_lib,
  include_directories : include_directories('.'),
  dependencies : [pamhil_client_dep, pamhil_common_dep, pamsecurity_dep, pammcap_dep, pamplant_dep, pamsafety_dep, m_dep])

pamctl_exe = executable('pamctl', 'pamctl.c',
  dependencies : pamctl_core_dep,
  install : true)
