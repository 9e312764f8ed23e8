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
