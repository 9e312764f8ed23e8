# The 1D elastic tube. unit: fluid and walls against closed forms, the monolithic reference
# solver. verification: partitioned Gauss-Seidel against the monolithic solution and its
# stability against the closed form of docs/tube_stability.md.
add_library(partita_tube_reference STATIC monolithic.cpp partitioned.cpp)
target_include_directories(partita_tube_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(partita_tube_reference PUBLIC partita_tube_fluid partita_tube_solid
  PRIVATE partita_warnings)

partita_add_gtest(test_tube
  SOURCES test_fluid.cpp test_wall.cpp test_monolithic.cpp
  LIBS partita_tube_fluid partita_tube_solid partita_tube_reference
  LABELS unit)
partita_add_gtest(test_tube_verification
  SOURCES test_partitioned.cpp test_stability.cpp
  LIBS partita_tube_fluid partita_tube_solid partita_tube_reference
  LABELS verification)
