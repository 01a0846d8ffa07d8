# libpamplant (stub: the plant work fills this in)
pamplant_dep = declare_dependency(include_directories : include_directories('.'))
