# Restart from checkpoints (issue 6): real `fsi run` processes killed and restarted, and the
# refusals of unusable checkpoints. Unit tests of the coupler's state are in tests/coupler.
partita_add_gtest(test_restart SOURCES test_restart.cpp LIBS partita_coupler_core partita_hdf5 partita_eigen
  LABELS integration fault)
target_include_directories(test_restart PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_restart fsi partita-coupler partita-tube-fluid partita-tube-solid)

# Branching a run from another run's checkpoint (fsi run CASE --from): real processes; the
# checkpoint of format 2 is made with the coupler's own reader and checksum.
partita_add_gtest(test_branch SOURCES test_branch.cpp
  LIBS partita_coupler_core partita_interfaces partita_hdf5 partita_eigen partita_json LABELS integration fault)
target_include_directories(test_branch PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_branch fsi partita-coupler partita-tube-fluid partita-tube-solid)
