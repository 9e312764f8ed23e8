# fsi: the one command users run. Validates a case, creates the run folder, starts the coupler
# and the participants, shows progress, and stops everything cleanly on failure or Ctrl-C.
add_executable(fsi main.cpp run_folder.cpp supervisor.cpp overrides.cpp tools.cpp
  settings_check.cpp)
target_link_libraries(fsi PRIVATE partita_coupler_core partita_toml partita_json partita_warnings)
# Where fsi finds its Python tools (tools.cpp): installed, <bin>/../share/partita/tools (the
# relative path below); the fsi of the build tree (and only it), this source tree's tools/.
file(RELATIVE_PATH PARTITA_BIN_TO_TOOLS /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_DATADIR}/partita/tools)
target_compile_definitions(fsi PRIVATE PARTITA_SOURCE_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools"
  PARTITA_BUILD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  PARTITA_BIN_TO_TOOLS="${PARTITA_BIN_TO_TOOLS}" PARTITA_DEFAULT_PYTHON="${FSI_PYTHON}")

install(TARGETS fsi COMPONENT programs)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/ DESTINATION ${CMAKE_INSTALL_DATADIR}/partita/tools
  COMPONENT programs FILES_MATCHING PATTERN "*.py")
