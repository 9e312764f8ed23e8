# fsi: the one command users run. Validates a case, creates the run folder, starts the coupler
# and the participants, shows progress, and stops everything cleanly on failure or Ctrl-C.
add_executable(fsi main.cpp run_folder.cpp supervisor.cpp overrides.cpp)
target_link_libraries(fsi PRIVATE partita_coupler_core partita_toml partita_warnings)
target_compile_definitions(fsi PRIVATE PARTITA_TOOLS_DIR="${CMAKE_SOURCE_DIR}/tools")
