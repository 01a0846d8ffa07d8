# tests/unit/server (to be filled in)
