partita_add_gtest(test_common SOURCES test_config.cpp test_input_limits.cpp LIBS partita_common
  LABELS unit fault)
