# Tests of fluid_participant (filled in by the work on it).
