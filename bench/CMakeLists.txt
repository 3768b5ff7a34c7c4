# Kernel benchmarks (Google Benchmark): make bench, or build/bench/eq_bench directly.
file(GLOB EQ_BENCH_SOURCES CONFIGURE_DEPENDS *_bench.cpp)
add_executable(eq_bench ${EQ_BENCH_SOURCES})
target_link_libraries(eq_bench PRIVATE eqlib eq_warnings benchmark::benchmark_main)
# The decode-plus-encode floor of the whole-pipeline benchmarks (bench/run.sh).
add_executable(eq_floor floor.cpp)
target_link_libraries(eq_floor PRIVATE eqapp CLI11::CLI11 eq_warnings)
# bench/torch_load_bench.cpp's default model, a test fixture.
target_compile_definitions(eq_bench PRIVATE EQ_BENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
