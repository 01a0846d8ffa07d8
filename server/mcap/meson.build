# server/mcap: libpammcap, MCAP files written in C (docs/observability.md):
# the generic writer (records, zstd chunks, indexes, summary) and the pamhil
# channels on it. Pure file writing: no DDS calls, no threads.
zstd_dep = dependency('libzstd')
pammcap_lib = static_library('pammcap',
  'mcap_crc32.c', 'mcap_writer.c', 'pamhil_mcap.c',
  dependencies : [pamhil_json_dep, zstd_dep, thread_dep])
pammcap_dep = declare_dependency(link_with : pammcap_lib,
  include_directories : include_directories('.'),
  dependencies : [pamhil_json_dep, zstd_dep, thread_dep])
