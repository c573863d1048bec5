# Tests of bench/ (owner: fill in).
