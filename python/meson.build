# python/: the pamhil package, pure Python on ctypes over libpamhil-client
# (docs/python.md). Installed where Debian's python3 finds it (its purelib);
# copied into the build tree (build/python/pamhil) so that the tests and
# pamhil-test's Python controllers import the package of this build.
python3_debian = import('python').find_installation('/usr/bin/python3')
subdir('pamhil')
