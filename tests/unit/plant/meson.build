# tests/unit/plant (to be filled in)
