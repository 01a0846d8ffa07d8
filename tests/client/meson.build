# tests/client: libpamhil-client as its users get it (docs/client.md)
meson_prog = find_program('meson')

# `meson install --destdir`, a program built with pkg-config only, against a
# lockstep pamhild
test('client_installed', find_program('python3'),
  args : [files('test_client_installed.py'), '84', meson_prog.full_path()],
  env : test_env, depends : [pamhild, pamhil_client_lib],
  suite : ['integration', 'client'], timeout : 300, is_parallel : false)
