# libpamsafety (stub: the safety work fills this in)
pamsafety_dep = declare_dependency(include_directories : include_directories('.'))
