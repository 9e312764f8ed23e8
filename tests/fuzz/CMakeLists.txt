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
set(hub_src ${CMAKE_SOURCE_DIR}/coupler/transport/hub.cpp ${CMAKE_SOURCE_DIR}/coupler/transport/frames.cpp ${CMAKE_SOURCE_DIR}/common/src/strings.cpp
  ${CMAKE_SOURCE_DIR}/common/src/printable.cpp)
# The case-file reader, with toml++ compiled in (header-only) so it is instrumented too.
set(case_src ${CMAKE_SOURCE_DIR}/common/src/config.cpp ${CMAKE_SOURCE_DIR}/common/src/strings.cpp
  ${CMAKE_SOURCE_DIR}/common/src/names.cpp ${CMAKE_SOURCE_DIR}/common/src/printable.cpp
  ${CMAKE_SOURCE_DIR}/common/src/input_file.cpp)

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
# float-cast-overflow is left out: toml++ 3.3's formatter (toml_formatter.inl:94) casts log10 of
# a float below 1 to size_t when it estimates an array's width for line wrapping, which UBSan
# flags on the first case file with `size = [0.1, ...]`; it decides one line or several only.
# NDEBUG as in the Release build and Debian's libtomlplusplus: toml++ 3.3 asserts in parse_key
# on `[` + newline (regressions-case/open_header.toml), which without the assertion is the
# parse error "expected bare key starting character" (fsi check reports it, exit 2).
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/bin/fuzz_case
  COMMAND ${PARTITA_CLANGXX} ${fuzz_flags} -fno-sanitize=float-cast-overflow -DNDEBUG
          -DTOML_HEADER_ONLY=1
          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_case.cpp ${case_src} -o ${CMAKE_BINARY_DIR}/bin/fuzz_case
  DEPENDS fuzz_case.cpp ${case_src} ${CMAKE_SOURCE_DIR}/common/include/partita/common/config.hpp
          ${CMAKE_SOURCE_DIR}/common/include/partita/common/input_file.hpp
  COMMENT "clang libFuzzer: fuzz_case" VERBATIM)
add_custom_target(fuzzers ALL DEPENDS ${CMAKE_BINARY_DIR}/bin/fuzz_wire ${CMAKE_BINARY_DIR}/bin/fuzz_hub
  ${CMAKE_BINARY_DIR}/bin/fuzz_case)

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
# The case-file reader, seeded with every case of cases/ and a deep header (the regression of
# the stack overflow); -max_len lets mutations grow past libFuzzer's 4 kB default.
add_test(NAME fuzz.case
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
    sh -c "rm -rf corpus-case && mkdir -p corpus-case && for f in '${CMAKE_SOURCE_DIR}'/cases/*/case.toml; do cp \"$f\" corpus-case/$(basename $(dirname \"$f\")).toml; done && '${CMAKE_BINARY_DIR}/bin/fuzz_case' -max_total_time=${FUZZ_SECONDS} -max_len=65536 -print_final_stats=1 corpus-case '${CMAKE_CURRENT_SOURCE_DIR}/regressions-case'"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(fuzz.case PROPERTIES LABELS "fuzz;fault" TIMEOUT 300)
