# A project outside Partita's tree that couples its own solver: all it knows of Partita is
# find_package(Partita). Built by tests/install/test_external_project.sh against an installed
# prefix (CMAKE_PREFIX_PATH); PARTITA_REQUEST is the version it asks for.
cmake_minimum_required(VERSION 3.25)
project(partita_external_user LANGUAGES CXX)

set(PARTITA_REQUEST "0.1" CACHE STRING "Partita version to ask find_package for")
find_package(Partita ${PARTITA_REQUEST} REQUIRED)

add_executable(my_solver my_solver.cpp)
target_link_libraries(my_solver PRIVATE Partita::interfaces)
# What CMake's package said, to compare with what the linked library says.
target_compile_definitions(my_solver PRIVATE PACKAGE_VERSION="${Partita_VERSION}")
