# partita_mesh: gmsh meshes for every program that needs one (partita-solid's finite elements,
# partita-fluid2d's bodies from a gmsh geometry): the own ASCII .msh reader, the gmsh module
# for .geo files, physical groups, and the element code (shape functions, quadrature, HRZ
# lumping) both sides need for the same nodal weights. It depends on partita_common only, so
# the fluid links it without the solid's solvers (docs/DESIGN_mesh.md).
add_library(partita_mesh STATIC
  src/mesh.cpp
  src/reader.cpp
  src/msh_reader.cpp
  src/element.cpp
  src/quadrature.cpp
  src/lumped.cpp)
target_include_directories(partita_mesh PUBLIC include)
target_link_libraries(partita_mesh PUBLIC partita_common PRIVATE partita_warnings ${CMAKE_DL_LIBS})

# The gmsh module (gmsh_module.cpp), loaded by reader.cpp with dlopen only when gmsh is needed
# (a .geo to mesh): loading libgmsh and OpenCASCADE is most of a small run's start-up.
# Programs that read meshes depend on it being built.
add_library(partita_mesh_gmsh MODULE src/gmsh_module.cpp)
target_link_libraries(partita_mesh_gmsh PRIVATE partita_gmsh partita_warnings)
add_dependencies(partita_mesh partita_mesh_gmsh)
# Installed where reader.cpp looks for it, <bin>/../lib (not the multiarch library folder).
install(TARGETS partita_mesh_gmsh LIBRARY DESTINATION lib COMPONENT programs)
