# The 1D elastic tube. unit: fluid and walls against closed forms, the monolithic reference
# solver. verification: partitioned Gauss-Seidel against the monolithic solution and its
# stability against the closed form of docs/tube_stability.md.
add_library(partita_tube_reference STATIC monolithic.cpp partitioned.cpp)
target_include_directories(partita_tube_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(partita_tube_reference PUBLIC partita_tube_fluid partita_tube_solid
  PRIVATE partita_warnings)

partita_add_gtest(test_tube
  SOURCES test_fluid.cpp test_wall.cpp test_monolithic.cpp test_restart_state.cpp
  LIBS partita_tube_fluid partita_tube_solid partita_tube_reference
  LABELS unit)
partita_add_gtest(test_tube_verification
  SOURCES test_partitioned.cpp test_stability.cpp
  LIBS partita_tube_fluid partita_tube_solid partita_tube_reference
  LABELS verification)

# The participant programs as real processes against a Hub: restart from a saved state is bitwise.
partita_add_gtest(test_tube_programs SOURCES test_program_restart.cpp
  LIBS partita_transport partita_interfaces partita_zmq LABELS integration)
target_include_directories(test_tube_programs PRIVATE ${CMAKE_SOURCE_DIR}/tests/interfaces)
add_dependencies(test_tube_programs partita-tube-fluid partita-tube-solid partita-test-fault-solid)

# Restart through fsi with the ring wall and the Python tube law (solids tests/restart does not use).
partita_add_gtest(test_tube_fsi_restart SOURCES test_fsi_restart.cpp LIBS partita_hdf5 partita_eigen
  LABELS integration)
target_include_directories(test_tube_fsi_restart PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_tube_fsi_restart fsi partita-coupler partita-tube-fluid partita-tube-solid)
