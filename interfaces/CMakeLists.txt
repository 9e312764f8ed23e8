# partita_interfaces: the participant library (what solvers link to) and the wire codec (which
# the coupler shares). See PROTOCOL.md for the format other languages implement. Installed and
# exported as Partita::interfaces (find_package(Partita), partita.pc); its dependencies are
# ZeroMQ (cppzmq, private) and partita_common (toml++).
file(GLOB PARTITA_INTERFACES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(partita_interfaces STATIC ${PARTITA_INTERFACES_SOURCES})
add_library(Partita::interfaces ALIAS partita_interfaces)
set_target_properties(partita_interfaces PROPERTIES EXPORT_NAME interfaces
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(partita_interfaces PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(partita_interfaces PUBLIC partita_common
  PRIVATE cppzmq $<BUILD_INTERFACE:partita_warnings>)

# partita_state: state.hpp alone (header-only), for solver libraries that serialize their restart
# state without linking the participant library and ZeroMQ.
add_library(partita_state INTERFACE)
target_include_directories(partita_state INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(partita_state INTERFACE partita_common)

install(TARGETS partita_interfaces EXPORT PartitaTargets COMPONENT interfaces
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/partita DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT interfaces)
install(FILES PROTOCOL.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT interfaces)
