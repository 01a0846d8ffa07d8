# tests/bench (to be filled in)
