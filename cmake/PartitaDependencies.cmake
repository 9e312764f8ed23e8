# The seven declared dependencies, each as a CMake target. Debian 12 facts this relies on:
# - Eigen 3.4 and cppzmq 4.9 ship CMake configs; cppzmq brings libzmq as target `libzmq`.
# - SUNDIALS 6.4 ships a config; its targets are SUNDIALS::<package>_shared.
# - HDF5's FindHDF5 needs the C language enabled and links hdf5::hdf5 plus hdf5::hdf5_cpp.
# - SuiteSparse 5.12 and gmsh 4.8 ship no CMake config: we make imported targets here.
# The participant library needs only the first two (ZeroMQ through cppzmq, and toml++); with
# FSI_INTERFACES_ONLY the rest is not looked for.

find_package(cppzmq REQUIRED)
find_package(tomlplusplus REQUIRED)
add_library(partita_zmq INTERFACE)
target_link_libraries(partita_zmq INTERFACE cppzmq)
add_library(partita_toml INTERFACE)
target_link_libraries(partita_toml INTERFACE tomlplusplus::tomlplusplus)
if(FSI_INTERFACES_ONLY)
  return()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)

foreach(comp ida_shared kinsol_shared nvecserial_shared sunlinsolklu_shared sunmatrixsparse_shared)
  if(NOT TARGET SUNDIALS::${comp})
    message(FATAL_ERROR "SUNDIALS was found but has no target SUNDIALS::${comp}; install libsundials-dev 6.x")
  endif()
endforeach()
add_library(partita_sundials INTERFACE)
target_link_libraries(partita_sundials INTERFACE SUNDIALS::ida_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunlinsolklu_shared SUNDIALS::sunmatrixsparse_shared)

add_library(partita_hdf5 INTERFACE)
target_link_libraries(partita_hdf5 INTERFACE hdf5::hdf5 hdf5::hdf5_cpp)

# nlohmann/json 3.11 (nlohmann-json3-dev, header-only, ships a config): summary.json, written by
# the coupler and fsi and read by fsi, with every string escaped by the library.
find_package(nlohmann_json 3.10 REQUIRED)
add_library(partita_json INTERFACE)
target_link_libraries(partita_json INTERFACE nlohmann_json::nlohmann_json)

# SuiteSparse: headers in /usr/include/suitesparse, one library per package.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
add_library(partita_suitesparse INTERFACE)
target_include_directories(partita_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
foreach(lib cholmod umfpack klu amd colamd camd ccolamd btf suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY NAMES ${lib} REQUIRED)
  target_link_libraries(partita_suitesparse INTERFACE ${SUITESPARSE_${lib}_LIBRARY})
endforeach()

# gmsh 4.8: gmsh.h and libgmsh.so, no config.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
add_library(partita_gmsh INTERFACE)
target_include_directories(partita_gmsh SYSTEM INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(partita_gmsh INTERFACE ${GMSH_LIBRARY})

add_library(partita_eigen INTERFACE)
target_link_libraries(partita_eigen INTERFACE Eigen3::Eigen)
