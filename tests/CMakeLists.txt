# Test suite. Each subfolder mirrors the part of the tree it tests. Labels:
#   unit (closed forms, in-process), integration (real processes), verification (references),
#   fault (bad input, killed processes).
include(GoogleTest)

# partita_add_gtest(<name> SOURCES a.cpp ... LIBS lib ... [LABELS l ...])
function(partita_add_gtest name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS} GTest::gtest GTest::gtest_main partita_warnings)
  target_compile_definitions(${name} PRIVATE
    PARTITA_SOURCE_DIR="${CMAKE_SOURCE_DIR}" PARTITA_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(NOT A_LABELS)
    set(A_LABELS unit)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  # Labels are set by a script ctest reads after the discovered tests: given to
  # gtest_discover_tests(PROPERTIES LABELS a b), the list was split on its way through the
  # generated script and only the first label reached the tests (`ctest -L fault` missed every
  # "integration fault" test).
  set(labels_script ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_script}
    "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${A_LABELS}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_script})
endfunction()

foreach(d deps common interfaces coupler tube integration restart solid solid_participant fluid
          fluid_participant fsi tools fuzz install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt AND NOT "${d}" IN_LIST FSI_SKIP)
    add_subdirectory(${d})
  endif()
endforeach()
