# Restart from checkpoints (issue 6): real `fsi run` processes killed and restarted, and the
# refusals of unusable checkpoints. Unit tests of the coupler's state are in tests/coupler.
partita_add_gtest(test_restart SOURCES test_restart.cpp LIBS partita_hdf5 partita_eigen
  LABELS integration fault)
target_include_directories(test_restart PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_restart fsi partita-coupler partita-tube-fluid partita-tube-solid)
