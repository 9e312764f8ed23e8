partita_add_gtest(test_acceleration SOURCES test_acceleration.cpp LIBS partita_acceleration)
partita_add_gtest(test_iqn_imvj SOURCES test_iqn_imvj.cpp LIBS partita_acceleration)
partita_add_gtest(test_scheme SOURCES test_scheme.cpp LIBS partita_coupler_core)
partita_add_gtest(test_case_errors SOURCES test_case_errors.cpp LIBS partita_coupler_core LABELS unit fault)
partita_add_gtest(test_acceleration_state SOURCES test_acceleration_state.cpp LIBS partita_acceleration)
partita_add_gtest(test_scheme_restart SOURCES test_scheme_restart.cpp LIBS partita_coupler_core)
partita_add_gtest(test_mapping SOURCES test_mapping.cpp LIBS partita_mapping)
partita_add_gtest(test_mapping_flag SOURCES test_mapping_flag.cpp LIBS partita_mapping)
partita_add_gtest(test_mapping_errors SOURCES test_mapping_errors.cpp LIBS partita_mapping LABELS unit fault)
partita_add_gtest(test_mapped_link SOURCES test_mapped_link.cpp LIBS partita_coupler_core)
# The checkpoint file: renamed, moved or edited parts refused; a full disk (a tmpfs, as root).
partita_add_gtest(test_checkpoint_file SOURCES test_checkpoint_file.cpp
  LIBS partita_coupler_core partita_hdf5 LABELS unit fault)
partita_add_gtest(test_protocol_defaults SOURCES test_protocol_defaults.cpp LIBS partita_coupler_core)
