# partita_tube_solid: wall models of the elastic tube (tube law without inertia, thin ring with
# inertia). partita-tube-solid: the participant program around them.
add_library(partita_tube_solid STATIC src/wall.cpp src/settings.cpp)
target_include_directories(partita_tube_solid PUBLIC include)
target_link_libraries(partita_tube_solid PUBLIC partita_common partita_eigen PRIVATE partita_state
  partita_warnings)
set_target_properties(partita_tube_solid PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(partita-tube-solid main.cpp)
target_link_libraries(partita-tube-solid PRIVATE partita_tube_solid partita_interfaces partita_warnings)
install(TARGETS partita-tube-solid COMPONENT programs)
