# Google Benchmark suite (issue 7): -DAUTORVO_BUILD_BENCHMARKS=ON, then build bench_autorvo.
# The constructed worlds are shared with `autorvo bench` (headless/bench_scenarios.cpp).
find_package(benchmark CONFIG REQUIRED)
add_executable(bench_autorvo bench_autorvo.cpp ${CMAKE_SOURCE_DIR}/headless/bench_scenarios.cpp)
target_link_libraries(bench_autorvo PRIVATE arvo_methods arvo_data arvo_eval benchmark::benchmark Threads::Threads)
