# partita_interfaces: the participant library (what solvers link to) and the wire codec (which
# the coupler shares). See PROTOCOL.md for the format other languages implement.
file(GLOB PARTITA_INTERFACES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT PARTITA_INTERFACES_SOURCES)
  set(PARTITA_INTERFACES_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp)
  file(WRITE ${PARTITA_INTERFACES_SOURCES} "// no sources yet\n")
endif()
add_library(partita_interfaces STATIC ${PARTITA_INTERFACES_SOURCES})
target_include_directories(partita_interfaces PUBLIC include)
target_link_libraries(partita_interfaces PUBLIC partita_common PRIVATE partita_zmq partita_warnings)
set_target_properties(partita_interfaces PROPERTIES POSITION_INDEPENDENT_CODE ON)

# partita_state: state.hpp alone (header-only), for solver libraries that serialize their restart
# state without linking the participant library and ZeroMQ.
add_library(partita_state INTERFACE)
target_include_directories(partita_state INTERFACE include)
target_link_libraries(partita_state INTERFACE partita_common)
