# Tests of the Python tools (tools/chart.py, tools/report.py) with Debian's /usr/bin/python3.
#   tools.unit: closed forms, CSV writing, HTML escaping, on synthetic folders (no processes).
#   tools.integration: a 2x2 sweep through fsi, its stability map, run charts and reports, and
#   the reports rendered by headless Chromium.
add_test(NAME tools.unit
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_tools.py unit
          --source ${CMAKE_SOURCE_DIR})
set_tests_properties(tools.unit PROPERTIES LABELS unit TIMEOUT 60)

add_test(NAME tools.integration
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_tools.py integration
          --source ${CMAKE_SOURCE_DIR} --fsi $<TARGET_FILE:fsi>)
set_tests_properties(tools.integration PROPERTIES LABELS integration TIMEOUT 120)

# cases/turek_hron_cfd3/stats.py on synthetic histories with known frequency, means, amplitudes.
add_test(NAME tools.cfd3_stats
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_cfd3_stats.py
          --source ${CMAKE_SOURCE_DIR})
set_tests_properties(tools.cfd3_stats PROPERTIES LABELS unit TIMEOUT 60)

# cases/schaefer_turek_2d2/stats.py and convergence.py on synthetic histories with known coefficients.
add_test(NAME tools.2d2_stats
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_2d2_stats.py
          --source ${CMAKE_SOURCE_DIR})
set_tests_properties(tools.2d2_stats PROPERTIES LABELS unit TIMEOUT 60)

# tools/fsi_stats.py (Turek-Hron FSI2/FSI3 periodic values) on synthetic run folders.
add_test(NAME tools.fsi_stats
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_fsi_stats.py
          --source ${CMAKE_SOURCE_DIR})
set_tests_properties(tools.fsi_stats PROPERTIES LABELS unit TIMEOUT 60)

# tools/grid_trend.py (observed order, Richardson extrapolation, GCI) on synthetic FSI1 runs.
add_test(NAME tools.grid_trend
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_grid_trend.py
          --source ${CMAKE_SOURCE_DIR})
set_tests_properties(tools.grid_trend PROPERTIES LABELS unit TIMEOUT 60)
