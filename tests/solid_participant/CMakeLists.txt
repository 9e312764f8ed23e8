# Tests of solid_participant (filled in by the work on it).
