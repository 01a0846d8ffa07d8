# tests/client: libpamhil-client as its users get it (docs/client.md)
meson_prog = find_program('meson')

# `meson install --destdir`, a program built with pkg-config only, against a
# lockstep pamhild
test('client_installed', find_program('python3'),
  args : [files('test_client_installed.py'), '84', meson_prog.full_path()],
  env : test_env, depends : [pamhild, pamhil_client_lib],
  suite : ['integration', 'client'], timeout : 300, is_parallel : false)

client_oneshot = executable('client_oneshot', 'client_oneshot.c', dependencies : pamhil_client_dep)
# 100 fresh clients in a row, each one Disturbance or one StepRequest, with
# stress-ng --cpu 1 beside them: every one confirmed and applied once
test('oneshot', find_program('python3'), args : [files('test_oneshot.py'), '85'],
  env : test_env, depends : [pamhild, client_oneshot],
  suite : ['integration', 'client'], timeout : 900, is_parallel : false)

client_stream = executable('client_stream', 'client_stream.c', dependencies : [pamhil_client_dep, cyclonedds_dep])
# the sample subscription (every PlantState of a 1 kHz sim run, every state
# and StepReply of a lockstep run), the reader option, status_after, flush
test('client_stream', find_program('python3'), args : [files('test_stream.py'), '86'],
  env : test_env, depends : [pamhild, client_stream],
  suite : ['integration', 'client'], timeout : 300, is_parallel : false)
