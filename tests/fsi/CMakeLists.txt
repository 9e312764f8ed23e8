# The Turek-Hron FSI scenes through `fsi run`, as a user runs them: partita-fluid2d and
# partita-solid coupled by the coupler with mapped interfaces. Short coarse versions of the
# cases (the full runs and their numbers are in BENCHMARKS.md).
partita_add_gtest(test_turek_hron_fsi SOURCES test_turek_hron_fsi.cpp
  LIBS partita_hdf5 partita_eigen LABELS integration verification)
target_include_directories(test_turek_hron_fsi PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_turek_hron_fsi fsi partita-coupler partita-fluid2d partita-solid)
# fsi check with partita-fluid2d --check and partita-solid --check.
partita_add_gtest(test_check_settings_fsi SOURCES test_check_settings_fsi.cpp
  LIBS partita_hdf5 partita_eigen LABELS integration fault)
target_include_directories(test_check_settings_fsi PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_check_settings_fsi fsi partita-coupler partita-fluid2d partita-solid)
