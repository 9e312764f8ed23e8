# Benchmarks: programs that print measurements; not run by ctest. Build Release for numbers.
add_executable(bench_transport_roundtrip transport_roundtrip.cpp)
target_link_libraries(bench_transport_roundtrip PRIVATE partita_transport partita_interfaces
  partita_zmq partita_warnings)
