# Tests of renderer/ (owner: fill in).
