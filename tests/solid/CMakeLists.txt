# Nonlinear finite-element solid (solid/fem).
# test_fem: unit tests against closed forms and finite differences (about 3 s).
partita_add_gtest(test_fem
  SOURCES test_material.cpp test_element.cpp test_patch.cpp test_cantilever.cpp
          test_case_errors.cpp test_dynamics.cpp test_field_output.cpp
          test_pressure.cpp test_ida.cpp test_static_solver.cpp test_msh_reader.cpp
          test_free_body.cpp test_follower_traction.cpp test_assembly_cache.cpp
          test_reactions.cpp
          fem_test_util.cpp
  LIBS partita_fem partita_common partita_hdf5
  LABELS unit)
# test_ida.cpp also tests the SUNDIALS adapter, whose header is private to partita_fem.
target_include_directories(test_fem PRIVATE ${PROJECT_SOURCE_DIR}/solid/fem/src)
# test_fem_contact: frictionless contact (tangents against finite differences, patch tests,
# penalty and augmented Lagrange, cutback, Hertz against its closed form; about 15 s).
partita_add_gtest(test_fem_contact
  SOURCES test_contact.cpp test_contact_cases.cpp test_hertz.cpp fem_test_util.cpp
  LIBS partita_fem partita_common
  LABELS unit)
# test_fem_verification: the Turek-Hron CSM case files and cases/cantilever_3d at CI size against
# the references,
# with bounds from the convergence tables in BENCHMARKS.md (about 25 s, mostly CSM3).
partita_add_gtest(test_fem_verification
  SOURCES test_turek_hron_csm.cpp test_cantilever_3d.cpp fem_test_util.cpp
  LIBS partita_fem partita_common
  LABELS verification)
# test_fem_program: partita-solid as a process: the run folder of a standalone run (about 2 s).
partita_add_gtest(test_fem_program
  SOURCES test_solid_program.cpp fem_test_util.cpp
  LIBS partita_fem partita_common
  LABELS integration)
add_dependencies(test_fem_program partita-solid)
