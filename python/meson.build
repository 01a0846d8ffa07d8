# python/: the pamhil package, pure Python on ctypes over libpamhil-client
# (docs/python.md). Installed where Debian's python3 finds it; copied into
# the build tree (build/python/pamhil) so that the tests and pamhil-test's
# Python controllers import the package of this build.
python3_debian = import('python').find_installation('/usr/bin/python3')
# Debian's python3 reads /usr/lib/python3/dist-packages (prefix /usr) and
# /usr/local/lib/python3.X/dist-packages (prefix /usr/local); meson's own
# purelib under /usr/local (lib/python3/dist-packages) is not on its path
if get_option('prefix') == '/usr'
  pamhil_py_purelib = get_option('prefix') / 'lib' / 'python3' / 'dist-packages'
else
  pamhil_py_purelib = get_option('prefix') / 'lib' / ('python' + python3_debian.language_version()) / 'dist-packages'
endif
subdir('pamhil')
