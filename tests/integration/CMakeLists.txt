# Multi-process tests: real `fsi run` invocations of the cases, as a user runs them, and faults
# injected with real processes.
add_executable(partita-test-fault-solid fault_solid.cpp)
target_link_libraries(partita-test-fault-solid PRIVATE partita_interfaces partita_tube_solid
  partita_toml partita_warnings)

partita_add_gtest(test_tube_coupled
  SOURCES test_tube_coupled.cpp ${CMAKE_SOURCE_DIR}/tests/tube/monolithic.cpp
  LIBS partita_tube_fluid partita_tube_solid partita_hdf5
  LABELS integration verification)
partita_add_gtest(test_faults SOURCES test_faults.cpp LIBS partita_hdf5 partita_eigen LABELS integration fault)
foreach(t test_tube_coupled test_faults)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
endforeach()
# The programs these tests start must be built first.
foreach(t test_tube_coupled test_faults)
  add_dependencies(${t} fsi partita-coupler partita-tube-fluid partita-tube-solid
    partita-test-fault-solid)
endforeach()
partita_add_gtest(test_hosts SOURCES test_hosts.cpp LIBS partita_hdf5 partita_eigen
  LABELS integration)
target_include_directories(test_hosts PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_hosts fsi partita-coupler partita-tube-fluid partita-tube-solid)
# Hostile and careless inputs to fsi: names, non-regular or deep case files, --run-dir owners.
partita_add_gtest(test_hostile_inputs SOURCES test_hostile_inputs.cpp LIBS partita_hdf5 partita_eigen
  LABELS integration fault)
target_include_directories(test_hostile_inputs PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_hostile_inputs fsi partita-coupler partita-tube-fluid partita-tube-solid)
# Hostile peers and lost processes around a real run: a flood of bad frames without the token,
# a bind to every interface, a SIGKILLed coupler, the shared exit statuses.
partita_add_gtest(test_hostile_peers SOURCES test_hostile_peers.cpp
  LIBS partita_interfaces partita_zmq partita_hdf5 partita_eigen LABELS integration fault)
target_include_directories(test_hostile_peers PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_hostile_peers fsi partita-coupler partita-tube-fluid partita-tube-solid)
# fsi check with each participant program's --check; --set errors citing the argument.
partita_add_gtest(test_check_settings SOURCES test_check_settings.cpp LIBS partita_hdf5 partita_eigen
  partita_json
  LABELS integration fault)
target_include_directories(test_check_settings PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_check_settings fsi partita-coupler partita-tube-fluid partita-tube-solid)
