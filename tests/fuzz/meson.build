# tests/fuzz (to be filled in)
