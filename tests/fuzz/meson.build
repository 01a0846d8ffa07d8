# tests/fuzz: libFuzzer targets of the config parser, the DDS sample validator,
# the CAN frame decoder and pamhil-test's case files (docs/fuzzing.md). They need clang, and meson
# cannot mix compilers in one build, so fuzz.sh compiles them with clang
# straight from their sources into this build directory and runs them.
# Suite "fuzz": every target for 20 s from its seed corpus; 77 (skipped) when
# clang or its fuzzer runtime is missing, unless -Dfuzz=enabled.
fuzz_opt = get_option('fuzz')
if not fuzz_opt.disabled()
  fuzz_cc = find_program('clang-14', 'clang', required : fuzz_opt)
  fuzz_env = environment()
  fuzz_env.set('PAMHIL_FUZZ_OUT', meson.current_build_dir())
  fuzz_env.set('PAMHIL_FUZZ', fuzz_opt.enabled() ? 'enabled' : 'auto')
  fuzz_env.set('PAMHIL_FUZZ_SMOKE_S', '20')
  if fuzz_cc.found()
    fuzz_env.set('PAMHIL_FUZZ_CC', fuzz_cc.full_path())
  endif
  # alone: it keeps both cores busy, and the soak and RT tests measure timing
  test('fuzz_smoke', find_program('fuzz.sh'), args : ['smoke'],
    env : fuzz_env, suite : 'fuzz', timeout : 300, is_parallel : false)
endif
