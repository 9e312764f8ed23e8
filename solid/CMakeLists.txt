# Solid programs, one folder each: tube/ (wall laws of the elastic tube), fem/ (nonlinear FE).
foreach(d tube fem)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt AND NOT "${d}" IN_LIST FSI_SKIP)
    add_subdirectory(${d})
  endif()
endforeach()
