# partita_common: case-file reading, the error types and the version shared by every program.
# Installed with the participant library (Partita::common, a dependency of Partita::interfaces).

# The release and git revision (partita/common/version.hpp): generated before every build of
# this library by cmake/PartitaRevision.cmake, so the revision follows commits without a
# re-configure; rewritten only when it changes. Once here so that the file exists at generate time.
set(PARTITA_REVISION "" CACHE STRING
  "Revision recorded in --version and summaries instead of `git describe` (e.g. a tarball's)")
set(PARTITA_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/partita_version.cpp)
set(partita_revision_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp.in -DOUTPUT=${PARTITA_VERSION_CPP}
  -DVERSION=${PROJECT_VERSION} -DREVISION=${PARTITA_REVISION})
execute_process(COMMAND ${CMAKE_COMMAND} ${partita_revision_args}
  -P ${PROJECT_SOURCE_DIR}/cmake/PartitaRevision.cmake)
add_custom_target(partita_revision
  COMMAND ${CMAKE_COMMAND} ${partita_revision_args} -P ${PROJECT_SOURCE_DIR}/cmake/PartitaRevision.cmake
  BYPRODUCTS ${PARTITA_VERSION_CPP}
  VERBATIM)

add_library(partita_common STATIC src/config.cpp src/strings.cpp src/names.cpp src/printable.cpp
  src/input_file.cpp src/version_line.cpp src/settings_check.cpp src/window_csv.cpp
  ${PARTITA_VERSION_CPP})
add_dependencies(partita_common partita_revision)
add_library(Partita::common ALIAS partita_common)
set_target_properties(partita_common PROPERTIES EXPORT_NAME common POSITION_INDEPENDENT_CODE ON)
target_compile_features(partita_common PUBLIC cxx_std_20)
target_include_directories(partita_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# toml++ by its own imported target (not partita_toml), so the installed target names a
# dependency PartitaConfig.cmake can find; warnings are for building this tree only.
target_link_libraries(partita_common PUBLIC tomlplusplus::tomlplusplus
  PRIVATE $<BUILD_INTERFACE:partita_warnings>)

install(TARGETS partita_common EXPORT PartitaTargets COMPONENT interfaces
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/partita DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT interfaces)
