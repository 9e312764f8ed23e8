# partita-fluid2d as a participant (fluid/ns2d/include/partita/ns2d/participant.hpp): real
# `fsi run` processes with a Python rigid body (rigid_body.py) or partita-solid (IFEM,
# case_ifem_disk.toml) and in-process CoupledFluid tests.
partita_add_gtest(test_fluid_participant
  SOURCES test_fluid_participant.cpp test_fluid_participant_ifem.cpp test_fluid_outputs.cpp test_fluid_sharp_coupled.cpp
  LIBS partita_ns2d partita_ns2d_participant partita_fem partita_common partita_hdf5 partita_eigen
  LABELS integration verification fault)
target_include_directories(test_fluid_participant PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_fluid_participant fsi partita-coupler partita-fluid2d partita-solid)
# The FSI1 flag's fluid at D/40 against a near-Nyquist mode of the solid (about 40 s): apart
# from the `fsi run` tests so that it needs no programs.
partita_add_gtest(test_flag_window_mode
  SOURCES test_flag_window_mode.cpp
  LIBS partita_ns2d partita_ns2d_participant partita_common partita_hdf5
  LABELS verification)
target_include_directories(test_flag_window_mode PRIVATE ${CMAKE_SOURCE_DIR}/tests)
# The diagnostic behind that test (README of cases/turek_hron_fsi1): not run by ctest.
add_executable(probe_flag_oscillation probe_flag_oscillation.cpp)
target_link_libraries(probe_flag_oscillation PRIVATE partita_ns2d partita_ns2d_participant partita_common)
