# Benchmarks: programs that print measurements; not run by ctest. Build Release for numbers.
add_executable(bench_transport_roundtrip transport_roundtrip.cpp)
target_link_libraries(bench_transport_roundtrip PRIVATE partita_transport partita_interfaces
  partita_zmq partita_warnings)
add_executable(bench_ns2d_mixture_cost ns2d_mixture_cost.cpp)
target_link_libraries(bench_ns2d_mixture_cost PRIVATE partita_ns2d partita_warnings)
