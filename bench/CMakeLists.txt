# Kernel benchmarks (Google Benchmark): make bench, or build/bench/eq_bench directly.
file(GLOB EQ_BENCH_SOURCES CONFIGURE_DEPENDS *_bench.cpp)
add_executable(eq_bench ${EQ_BENCH_SOURCES})
target_link_libraries(eq_bench PRIVATE eqlib eq_warnings benchmark::benchmark_main)
# The decode-plus-encode floor of the whole-pipeline benchmarks (bench/run.sh).
add_executable(eq_floor floor.cpp)
target_link_libraries(eq_floor PRIVATE eqapp CLI11::CLI11 eq_warnings)
# The codec and hyperslab floors of eq-dataset's formats (bench/dataset.sh), when both are built.
if(TARGET eq_dataset_proto AND EQ_HDF5_FOUND)
  add_executable(eq_dataset_floor dataset_floor.cpp)
  target_include_directories(eq_dataset_floor SYSTEM PRIVATE ${EQ_HDF5_INCLUDE_DIRS})
  target_link_libraries(eq_dataset_floor PRIVATE eq_dataset eqapp eq_dataset_proto
                        PkgConfig::EQ_HDF5 CLI11::CLI11 eq_warnings)
endif()
# bench/torch_load_bench.cpp's default model, a test fixture.
target_compile_definitions(eq_bench PRIVATE EQ_BENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
