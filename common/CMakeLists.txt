# partita_common: case-file reading and the error types shared by every program.
add_library(partita_common STATIC src/config.cpp src/strings.cpp src/names.cpp src/printable.cpp
  src/input_file.cpp)
target_include_directories(partita_common PUBLIC include)
target_link_libraries(partita_common PUBLIC partita_toml PRIVATE partita_warnings)
set_target_properties(partita_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
