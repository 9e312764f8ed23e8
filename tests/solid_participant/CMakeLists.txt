# partita-solid as a participant (solid/fem/include/partita/fem/participant.hpp): the
# Dirichlet-Neumann mode through real `fsi run` processes with a Python traction "fluid"
# (traction_fluid.py), and the IFEM mode in process (about 20 s); test_interface_loads.cpp: free
# bodies, follower / dead traction and nodal forces, segments; test_ifem_clamp.cpp: IFEM clamps.
partita_add_gtest(test_solid_participant
  SOURCES test_solid_participant.cpp test_interface_loads.cpp test_ifem_clamp.cpp
  LIBS partita_fem partita_fem_participant partita_common partita_hdf5 partita_eigen
  LABELS integration verification fault)
target_include_directories(test_solid_participant PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_solid_participant fsi partita-coupler partita-solid)
