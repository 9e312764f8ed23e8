# partita_ns2d: 2D incompressible Navier-Stokes on a staggered Cartesian grid with immersed
# boundaries (docs/fluid_ns2d.md). Heavy Eigen code is split over several files so two cores
# compile it in parallel. Bodies from gmsh geometry read their mesh with partita_mesh (mesh/), the
# reader partita-solid uses, without the solid library.
add_library(partita_ns2d STATIC
  src/grid.cpp
  src/operators.cpp
  src/convection.cpp
  src/implicit_convection.cpp
  src/linear_solvers.cpp
  src/fast_poisson.cpp
  src/immersed.cpp
  src/sharp.cpp
  src/sharp_projection.cpp
  src/sharp_traction.cpp
  src/mixture.cpp
  src/solver.cpp
  src/solver_semi_implicit.cpp
  src/case.cpp
  src/gmsh_body.cpp
  src/output.cpp
  src/stress.cpp)
target_include_directories(partita_ns2d PUBLIC include)
target_link_libraries(partita_ns2d
  PUBLIC partita_common partita_mesh partita_eigen partita_suitesparse
  PRIVATE partita_hdf5 partita_warnings)

# The coupled loop (participant modes) is apart so that partita_ns2d does not need the transport.
add_library(partita_ns2d_participant STATIC
  src/participant.cpp src/participant_sharp.cpp src/participant_run.cpp
  src/participant_state.cpp)
target_link_libraries(partita_ns2d_participant
  PUBLIC partita_ns2d partita_interfaces PRIVATE partita_warnings)

add_executable(partita-fluid2d main.cpp)
target_link_libraries(partita-fluid2d PRIVATE partita_ns2d partita_ns2d_participant partita_warnings)
install(TARGETS partita-fluid2d COMPONENT programs)
