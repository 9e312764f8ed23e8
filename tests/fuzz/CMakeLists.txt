# libFuzzer targets, built with clang (Debian's clang and libclang-rt-14-dev) apart from the
# GCC build: -fsanitize=fuzzer,address,undefined. Each runs for a bounded time in the suite
# (label fuzz); a crash fails the test and leaves the input as crash-* in the build folder:
# add it to tests/fuzz/regressions/ so it is replayed ever after.
find_program(PARTITA_CLANGXX NAMES clang++-14 clang++)
if(NOT PARTITA_CLANGXX)
  message(WARNING "clang++ not found: fuzz targets are not built (install clang and libclang-rt-14-dev)")
  return()
endif()
set(FUZZ_SECONDS 25 CACHE STRING "Seconds each fuzz target runs in the test suite")
set(fuzz_flags -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -I${CMAKE_SOURCE_DIR}/interfaces/include -I${CMAKE_SOURCE_DIR}/common/include -I${CMAKE_SOURCE_DIR})
set(wire_src ${CMAKE_SOURCE_DIR}/interfaces/src/wire.cpp)
set(hub_src ${CMAKE_SOURCE_DIR}/coupler/transport/hub.cpp ${CMAKE_SOURCE_DIR}/common/src/strings.cpp)

add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/bin/fuzz_wire
  COMMAND ${PARTITA_CLANGXX} ${fuzz_flags} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_wire.cpp ${wire_src}
          -o ${CMAKE_BINARY_DIR}/bin/fuzz_wire
  DEPENDS fuzz_wire.cpp ${wire_src} ${CMAKE_SOURCE_DIR}/interfaces/include/partita/interfaces/wire.hpp
          ${CMAKE_SOURCE_DIR}/interfaces/include/partita/interfaces/state.hpp
  COMMENT "clang libFuzzer: fuzz_wire" VERBATIM)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/bin/fuzz_hub
  COMMAND ${PARTITA_CLANGXX} ${fuzz_flags} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_hub.cpp ${wire_src}
          ${hub_src} -lzmq -o ${CMAKE_BINARY_DIR}/bin/fuzz_hub
  DEPENDS fuzz_hub.cpp ${wire_src} ${hub_src} ${CMAKE_SOURCE_DIR}/coupler/transport/hub.hpp
  COMMENT "clang libFuzzer: fuzz_hub" VERBATIM)
add_custom_target(fuzzers ALL DEPENDS ${CMAKE_BINARY_DIR}/bin/fuzz_wire ${CMAKE_BINARY_DIR}/bin/fuzz_hub)

# Seed corpus: one valid frame of every message type, written by a small program of the main
# build; the fuzzers mutate from there. Regressions (crashers found before) are replayed first.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE partita_interfaces partita_warnings)
foreach(t wire hub)
  add_test(NAME fuzz.${t}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
      sh -c "rm -rf corpus-${t} && mkdir -p corpus-${t} && '$<TARGET_FILE:fuzz_seeds>' corpus-${t} && '${CMAKE_BINARY_DIR}/bin/fuzz_${t}' -max_total_time=${FUZZ_SECONDS} -print_final_stats=1 corpus-${t} '${CMAKE_CURRENT_SOURCE_DIR}/regressions'"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz.${t} PROPERTIES LABELS "fuzz;fault" TIMEOUT 300)
endforeach()
# An ordered replay (libFuzzer runs files given by name in that order, a corpus folder by size):
# the sequence that once completed the hub's handshake (fuzz_seeds.cpp, hub_sequence).
add_test(NAME fuzz.hub_sequence
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
    sh -c "rm -rf sequence-hub && mkdir -p sequence-hub && '$<TARGET_FILE:fuzz_seeds>' --hub-sequence sequence-hub && '${CMAKE_BINARY_DIR}/bin/fuzz_hub' sequence-hub/in-*"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(fuzz.hub_sequence PROPERTIES LABELS "fuzz;fault" TIMEOUT 120)
