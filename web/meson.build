# web/: the console pamhil-bridge serves (docs/observability.md). Bundled
# into build/web/console (the bridge's default --web-root) and installed
# into share/pamhil/console.
subdir('console')
