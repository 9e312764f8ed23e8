# Wire codec (unit), participant <-> hub in one process (unit), bad peers and timeouts (fault),
# the Python participant as a real process (integration).
partita_add_gtest(test_wire SOURCES test_wire.cpp LIBS partita_interfaces LABELS unit)
partita_add_gtest(test_transport SOURCES test_transport.cpp
  LIBS partita_transport partita_interfaces partita_zmq LABELS unit)
partita_add_gtest(test_restart_protocol SOURCES test_restart_protocol.cpp
  LIBS partita_transport partita_interfaces partita_zmq LABELS unit)
partita_add_gtest(test_state SOURCES test_state.cpp LIBS partita_interfaces LABELS unit)
partita_add_gtest(test_hub_faults SOURCES test_hub_faults.cpp
  LIBS partita_transport partita_interfaces partita_zmq LABELS fault)
partita_add_gtest(test_python_participant SOURCES test_python_participant.cpp
  LIBS partita_transport partita_interfaces partita_zmq LABELS integration)
# The Python participant pip-installed into a venv and used by a coupled run (skipped, exit 77,
# without python3-venv).
add_test(NAME python_participant_package
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_python_package.py ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:fsi> ${PROJECT_VERSION})
set_tests_properties(python_participant_package PROPERTIES LABELS integration SKIP_RETURN_CODE 77
  TIMEOUT 300)
# What a peer without the token can make the coupler queue while the hub is not reading.
partita_add_gtest(test_hub_stranger_queue SOURCES test_hub_stranger_queue.cpp
  LIBS partita_transport partita_interfaces partita_zmq LABELS fault)
