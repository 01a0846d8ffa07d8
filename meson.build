# pamhil - real-time hardware-in-the-loop server for pneumatic-artificial-muscle
# manipulators. One build: plant/ and safety/ libraries, the server and its
# clients, tests and benchmarks. See README.md and docs/.
project('pamhil', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>=1.0.0',
  default_options : [
    'c_std=gnu17',
    'warning_level=2',   # -Wall -Wextra
    'werror=true',
    'buildtype=debugoptimized',
    'b_ndebug=false',
  ])

cc = meson.get_compiler('c')
add_project_arguments('-D_GNU_SOURCE', language : 'c')

m_dep = cc.find_library('m')
thread_dep = dependency('threads')

# SUNDIALS 6.4.1 ships no pkg-config files: link its libraries directly.
sundials_dep = declare_dependency(dependencies : [
  cc.find_library('sundials_arkode'),
  cc.find_library('sundials_cvode'),
  cc.find_library('sundials_nvecserial'),
  cc.find_library('sundials_sunmatrixdense'),
  cc.find_library('sundials_sunlinsoldense'),
])
gsl_dep = dependency('gsl')
cyclonedds_dep = dependency('CycloneDDS')
inih_dep = dependency('inih')
cmocka_dep = dependency('cmocka')

idlc = find_program('idlc')
# Debian's python3 for the build's generators (idl/gen_types.py)
python3_sys = find_program('python3', dirs : ['/usr/bin'])
gnuplot = find_program('gnuplot', required : false)

# Cyclone DDS is pinned to loopback for every test and demo: its default
# config here multicasts out of the machine.
cyclone_loopback_xml = meson.current_source_dir() / 'tests' / 'cyclonedds-loopback.xml'
cyclone_uri = 'file://' + cyclone_loopback_xml

subdir('plant')
subdir('safety')
subdir('idl')
subdir('server')
subdir('examples')
subdir('python')
subdir('web')
subdir('tests')
