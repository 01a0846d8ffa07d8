# tests/integration/ctl (to be filled in)
