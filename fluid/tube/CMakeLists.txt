# partita_tube_fluid: quasi-1D incompressible flow in a compliant tube (staggered finite volumes,
# backward Euler, Newton). partita-tube-fluid: the participant program around it.
add_library(partita_tube_fluid STATIC src/fluid.cpp src/banded_lu.cpp src/settings.cpp)
target_include_directories(partita_tube_fluid PUBLIC include)
target_link_libraries(partita_tube_fluid PUBLIC partita_common partita_eigen PRIVATE partita_state
  partita_warnings)
set_target_properties(partita_tube_fluid PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(partita-tube-fluid main.cpp)
target_link_libraries(partita-tube-fluid PRIVATE partita_tube_fluid partita_interfaces partita_warnings)
install(TARGETS partita-tube-fluid COMPONENT programs)
