# Partita as others use it: installed (cmake --install) and linked from outside the tree.
#   install_external_project  FSI_INTERFACES_ONLY build, installed; an external CMake project
#                             (find_package) and a pkg-config build link it and run
#   install_programs          this build installed and moved; --version, fsi run, fsi chart
#   version_<program>         `<program> --version` prints the version and revision
#   version_revision_fallbacks  the revision outside git, given, and from git
# install_programs installs this build as it is: it needs every program built (cmake --build).
# The sub-build compiles with this build's compiler launcher (ccache), when it has one.
set(partita_launcher "${CMAKE_CXX_COMPILER_LAUNCHER}")
set(partita_programs)
foreach(p partita-coupler partita-tube-fluid partita-tube-solid partita-fluid2d partita-solid)
  if(TARGET ${p})
    list(APPEND partita_programs ${p})
  endif()
endforeach()
add_test(NAME install_external_project
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_external_project.sh ${PROJECT_SOURCE_DIR}
          ${PROJECT_VERSION} "${partita_launcher}")
set_tests_properties(install_external_project PROPERTIES LABELS integration TIMEOUT 900)

add_test(NAME install_programs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_installed_programs.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR} ${PROJECT_VERSION} "${partita_programs}")
set_tests_properties(install_programs PROPERTIES LABELS integration TIMEOUT 300)

string(REPLACE "." "\\." version_re "${PROJECT_VERSION}")
foreach(p fsi ${partita_programs})
  add_test(NAME version_${p} COMMAND ${p} --version)
  set_tests_properties(version_${p} PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "^${p} ${version_re} \\(revision [^)]+\\)")
endforeach()

# The revision without git ("unknown"), given (PARTITA_REVISION), and from this tree's git.
add_test(NAME version_revision_fallbacks
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/revision_test -P ${CMAKE_CURRENT_SOURCE_DIR}/revision_without_git.cmake)
set_tests_properties(version_revision_fallbacks PROPERTIES LABELS unit)
