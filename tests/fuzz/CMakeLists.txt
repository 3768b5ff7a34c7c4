# libFuzzer targets (tests/fuzz/README.md): one executable per fuzz_<target>.cpp.
#
# The targets link eq_fuzz_lib: the layers that read untrusted bytes (image I/O, records, JSON
# Lines, the JSON limits, the action layer, and the geometry under them), compiled from the
# library's own sources with coverage instrumentation, AddressSanitizer and
# UndefinedBehaviorSanitizer. Scorers, checks and batch jobs stay out: they read nothing the
# layers fuzzed here have not checked, and leaving them out halves the build.
# Configure with clang: cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DEQ_FUZZ=ON
#   -DEQ_BUILD_TESTS=OFF; tests/fuzz/run.sh does this, builds the targets and runs them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "EQ_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
endif()

set(EQ_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer)
set(eq ${CMAKE_SOURCE_DIR}/lib/eq)
file(GLOB EQ_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS ${eq}/io/*.cpp ${eq}/action/*.cpp)
list(APPEND EQ_FUZZ_LIB_SOURCES ${eq}/error.cpp ${eq}/diagnostics.cpp ${eq}/group.cpp ${eq}/transform.cpp
     ${eq}/canvas.cpp ${eq}/orbit.cpp ${eq}/imgproc.cpp ${eq}/translation.cpp ${eq}/record.cpp ${eq}/jsonl.cpp
     ${eq}/memory.cpp ${eq}/frame_echo.cpp
     ${eq}/json_limits.cpp ${eq}/plugin_library.cpp)
add_library(eq_fuzz_lib STATIC ${EQ_FUZZ_LIB_SOURCES})
target_include_directories(eq_fuzz_lib PUBLIC ${CMAKE_SOURCE_DIR}/lib)
target_compile_definitions(eq_fuzz_lib PRIVATE
  EQ_PLUGIN_BUILD_DIR="${CMAKE_BINARY_DIR}/plugins"
  EQ_PLUGIN_INSTALL_DIR="${CMAKE_INSTALL_PREFIX}/${EQ_PLUGIN_DIR}")
target_compile_options(eq_fuzz_lib PRIVATE -fsanitize=fuzzer-no-link ${EQ_FUZZ_SANITIZERS})
target_link_libraries(eq_fuzz_lib
  PUBLIC opencv_core opencv_imgproc Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE eq_warnings PNG::PNG JPEG::JPEG PkgConfig::LIBDEFLATE Threads::Threads ${CMAKE_DL_LIBS})
if(EQ_PCH)
  target_precompile_headers(eq_fuzz_lib PRIVATE ${EQ_PCH_HEADERS})
endif()
if(EQ_UNITY)
  set_target_properties(eq_fuzz_lib PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${EQ_UNITY_BATCH})
endif()

file(GLOB EQ_FUZZ_SOURCES CONFIGURE_DEPENDS fuzz_*.cpp)
foreach(src ${EQ_FUZZ_SOURCES})
  get_filename_component(target ${src} NAME_WE)
  add_executable(${target} ${src})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${EQ_FUZZ_SANITIZERS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer ${EQ_FUZZ_SANITIZERS})
  target_link_libraries(${target} PRIVATE eq_fuzz_lib eq_warnings)
  list(APPEND EQ_FUZZ_TARGETS ${target})
endforeach()
add_custom_target(eq_fuzz_targets DEPENDS ${EQ_FUZZ_TARGETS})
