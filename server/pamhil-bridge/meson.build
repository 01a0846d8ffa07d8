# server/pamhil-bridge: the Foxglove WebSocket bridge and the web console's
# server (docs/observability.md). A process of its own, on the DDS topics
# only (idl/); bridge_parts holds everything but main() for the unit tests.
lws_dep = dependency('libwebsockets')
bridge_jansson_dep = dependency('jansson')

bridge_web_root = meson.project_build_root() / 'web' / 'console'
bridge_web_root_installed = get_option('prefix') / get_option('datadir') / 'pamhil' / 'console'

bridge_parts_lib = static_library('bridge_parts',
  'bridge_codec.c',     # JSON of the topics, their JSON Schemas, the client decoder
  'bridge_proto.c',     # the Foxglove client ops parsed and checked
  'bridge_msg.c',       # shared payloads, the DDS -> WebSocket inbox
  'bridge_sendq.c',     # a client's bounded send queue
  'bridge_services.c',  # service calls: the ServerCommand and its reply
  'bridge_stats.c',     # latency window, RSS, CPU
  'bridge_args.c',      # the command line
  'bridge_dds.c',       # readers, writers, the taking thread
  'bridge_client.c',    # a client's queue and frames
  'bridge_fanout.c',    # rigs, advertisements, fan-out, time, stats
  'bridge_ops.c',       # a client's requests
  'bridge_server.c',    # the lws context, protocols, the console mount
  c_args : ['-DPAMHIL_BRIDGE_WEB_ROOT="' + bridge_web_root + '"',
            '-DPAMHIL_BRIDGE_WEB_ROOT_INSTALLED="' + bridge_web_root_installed + '"'],
  dependencies : [pamhil_common_dep, pamhil_json_dep, pamsecurity_dep, lws_dep, bridge_jansson_dep, thread_dep, m_dep])
bridge_parts_dep = declare_dependency(link_with : bridge_parts_lib,
  include_directories : include_directories('.'),
  dependencies : [pamhil_common_dep, pamhil_json_dep, pamsecurity_dep, lws_dep, bridge_jansson_dep, thread_dep, m_dep])

pamhil_bridge_exe = executable('pamhil-bridge', 'pamhil_bridge.c',
  dependencies : bridge_parts_dep,
  install : true)
