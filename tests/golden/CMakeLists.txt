# Tests of golden/ (owner: fill in).
