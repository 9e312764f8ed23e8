# What `cmake --install` puts beside the programs for others to build against: the CMake package
# (PartitaConfig.cmake, its version file and the exported targets, Partita::interfaces and
# Partita::common) and partita.pc. Both are relocatable: they find the prefix from where they
# lie, so `cmake --install build --prefix DIR` works for any DIR.
include(CMakePackageConfigHelpers)
set(PARTITA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Partita)

install(EXPORT PartitaTargets NAMESPACE Partita:: DESTINATION ${PARTITA_CMAKE_DIR}
  COMPONENT interfaces)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/PartitaConfig.cmake.in
  ${CMAKE_BINARY_DIR}/PartitaConfig.cmake INSTALL_DESTINATION ${PARTITA_CMAKE_DIR})
# 0.x releases change the API between minor versions: a request for 0.1 accepts 0.1.z only.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/PartitaConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/PartitaConfig.cmake ${CMAKE_BINARY_DIR}/PartitaConfigVersion.cmake
  DESTINATION ${PARTITA_CMAKE_DIR} COMPONENT interfaces)

# pkg-config: prefix relative to the .pc file's folder (${pcfiledir}).
file(RELATIVE_PATH PARTITA_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" PARTITA_PC_TO_PREFIX "${PARTITA_PC_TO_PREFIX}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/partita.pc.in ${CMAKE_BINARY_DIR}/partita.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/partita.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
  COMPONENT interfaces)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT interfaces)
