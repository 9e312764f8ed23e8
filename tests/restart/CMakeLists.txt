# Tests of restart (filled in by the work on it).
