partita_add_gtest(test_ns2d
  SOURCES test_ns2d_flow.cpp test_ns2d_immersed.cpp test_ns2d_output.cpp test_ns2d_case.cpp
    test_ns2d_stretched.cpp test_ns2d_mixture.cpp test_ns2d_fast_pressure.cpp
    test_ns2d_sharp.cpp test_ns2d_semi_implicit.cpp test_ns2d_boundary.cpp
  LIBS partita_ns2d partita_hdf5 LABELS unit)

# cases/turek_hron_cfd1 and cfd2 at the CI grid, through the program as a user runs it.
partita_add_gtest(test_ns2d_cfd1
  SOURCES test_ns2d_cfd1.cpp test_ns2d_boundary_program.cpp
  LIBS partita_common LABELS verification)
add_dependencies(test_ns2d_cfd1 partita-fluid2d)

# Bodies from gmsh geometry: outlines, surface points against partita-solid's IFEM points (it
# links partita_fem for that comparison only; partita_ns2d itself needs partita_mesh alone).
partita_add_gtest(test_ns2d_gmsh
  SOURCES test_ns2d_gmsh.cpp
  LIBS partita_ns2d partita_ns2d_participant partita_fem LABELS unit)

# Moving sharp bodies: bit-for-bit against the fixed body, exact uniform flow, refactorization
# counts, Galilean drag, Taylor-Couette against its closed form, the stress traction against
# the momentum balance (in-process, about 25 s in all).
partita_add_gtest(test_ns2d_sharp_moving
  SOURCES test_ns2d_sharp_moving.cpp
  LIBS partita_ns2d LABELS unit)

# partita-fluid2d as a process on grids too large for it and output folders it cannot make
# (every row is refused before the grid is allocated; about 1 s).
partita_add_gtest(test_ns2d_program_errors
  SOURCES test_ns2d_program_errors.cpp
  LIBS partita_common
  LABELS integration fault)
add_dependencies(test_ns2d_program_errors partita-fluid2d)
