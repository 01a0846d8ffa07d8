# tests/unit/safety (to be filled in)
