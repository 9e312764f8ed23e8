cmake_minimum_required(VERSION 3.25)
project(Partita VERSION 0.1.0 LANGUAGES C CXX
  DESCRIPTION "Partitioned fluid-structure co-simulation")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(FSI_WERROR "Treat compiler warnings as errors" ON)
option(FSI_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(FSI_BUILD_TESTS "Build the test suite" ON)
# Only the participant library (partita_common + partita_interfaces, installed as
# Partita::interfaces): needs ZeroMQ (cppzmq) and toml++, not the other four dependencies.
option(FSI_INTERFACES_ONLY "Build and install only the participant library" OFF)
# The interpreter of fsi's Python commands (sweep, chart, report); PARTITA_PYTHON overrides it
# when fsi runs.
set(FSI_PYTHON "/usr/bin/python3" CACHE STRING "Python 3 with numpy and matplotlib, for fsi's tools")
# Sub-folders of fluid/, solid/ and tests/ to leave out of this build tree (developer aid).
set(FSI_SKIP "" CACHE STRING "Folders of fluid/, solid/, tests/ not to build, e.g. fem;ns2d")

# All programs land in one folder so the launcher finds participants by name.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(PartitaDependencies)

# Warnings for our own code only (dependency headers are SYSTEM includes).
add_library(partita_warnings INTERFACE)
# -Wmissing-field-initializers fires on C++20 designated initializers that rely on member
# defaults ({.min = 0}), which is the idiom our options structs are built for.
target_compile_options(partita_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
# GCC 12 reports false -Wrestrict positives inside std::string concatenation at -O2
# (GCC bug 105329); keep the warning off until the compiler is fixed.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(partita_warnings INTERFACE -Wno-restrict)
endif()
if(FSI_WERROR)
  target_compile_options(partita_warnings INTERFACE -Werror)
endif()
if(FSI_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FSI_INTERFACES_ONLY)
  add_subdirectory(common)
  add_subdirectory(interfaces)
  include(PartitaPackaging)
  message(STATUS "FSI_INTERFACES_ONLY: the participant library alone (no programs, no tests)")
  return()
endif()

if(FSI_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

# Order follows the dependency graph: common <- interfaces <- {coupler, fluid, solid};
# common <- mesh <- {fluid/ns2d, solid/fem} (gmsh meshes, docs/DESIGN_mesh.md).
add_subdirectory(common)
add_subdirectory(interfaces)
add_subdirectory(coupler)
add_subdirectory(mesh)
add_subdirectory(fluid)
add_subdirectory(solid)
add_subdirectory(launcher)
add_subdirectory(bench)
include(PartitaPackaging)
if(FSI_BUILD_TESTS)
  add_subdirectory(tests)
endif()
