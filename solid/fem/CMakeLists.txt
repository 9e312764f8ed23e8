# partita_fem: total Lagrangian finite elements on gmsh meshes (library; the meshes come from
# partita_mesh, mesh/) and partita-solid (the standalone program). Heavy Eigen code is split
# over several translation units so that a 2-core build stays responsive.
add_library(partita_fem STATIC
  src/material.cpp
  src/kernel.cpp
  src/internal_force.cpp
  src/fbar_hex8.cpp
  src/model.cpp
  src/follower_pressure.cpp
  src/follower_traction.cpp
  src/contact.cpp
  src/surface_contact.cpp
  src/contact_setup.cpp
  src/linear_solver.cpp
  src/static_solver.cpp
  src/dynamic_solver.cpp
  src/ida_integrator.cpp
  src/sundials_ida.cpp
  src/case_setup.cpp
  src/point_output.cpp
  src/reactions.cpp
  src/field_output.cpp
  src/run_record.cpp
  src/participant.cpp)
target_include_directories(partita_fem PUBLIC include)
target_link_libraries(partita_fem
  PUBLIC partita_mesh partita_common partita_eigen
  PRIVATE partita_suitesparse partita_hdf5 partita_sundials partita_warnings)

# The coupled loop (participant modes) is apart so that partita_fem does not need the transport.
add_library(partita_fem_participant STATIC src/participant_run.cpp src/participant_state.cpp)
target_link_libraries(partita_fem_participant
  PUBLIC partita_fem partita_interfaces PRIVATE partita_warnings)

add_executable(partita-solid main.cpp)
target_link_libraries(partita-solid PRIVATE partita_fem partita_fem_participant partita_common
  partita_warnings)
install(TARGETS partita-solid COMPONENT programs)
