partita_add_gtest(test_common SOURCES test_config.cpp LIBS partita_common)
