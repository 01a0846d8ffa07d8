# libpamplant: the PAM manipulator model of Kotkas et al. 2022 (docs/model.md).
# No I/O on the hot path, no threads, no DDS, no CAN.
pamplant_sources = files(
  'pam_geometry.c',
  'pam_force.c',
  'pneumatics.c',
  'manipulator.c',
  'integrator.c',
  'rt_step.c',
  'root1d.c',
  'sundials_kinds.c',
  'statics.c',
  'presets.c',
  'params.c',
  'headline.c',
  'fit.c',
)
pamplant_inc = include_directories('.')
pamplant_lib = static_library('pamplant', pamplant_sources,
  include_directories : pamplant_inc,
  dependencies : [sundials_dep, gsl_dep, m_dep])
pamplant_dep = declare_dependency(
  link_with : pamplant_lib,
  include_directories : pamplant_inc,
  dependencies : [sundials_dep, gsl_dep, m_dep])
