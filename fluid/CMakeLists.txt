# Fluid programs, one folder each: tube/ (quasi-1D elastic tube).
foreach(d tube ns2d)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt AND NOT "${d}" IN_LIST FSI_SKIP)
    add_subdirectory(${d})
  endif()
endforeach()
