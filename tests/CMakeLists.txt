# Unit tests: one GoogleTest binary from tests/unit/*_test.cpp.
# CLI tests: one CTest test per tests/cli/*.sh script, tool paths passed in the environment.
# Documentation tests: every EXAMPLES pipeline of man/*.[17] and every examples/*.sh.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB EQ_UNIT_SOURCES CONFIGURE_DEPENDS unit/*_test.cpp)
# The tests that need the TorchScript plug-in build a binary of their own (below).
list(FILTER EQ_UNIT_SOURCES EXCLUDE REGEX "/torchscript_scorer_test\\.cpp$")
add_executable(eq_unit_tests ${EQ_UNIT_SOURCES} unit/test_support.cpp)
# imgcodecs and imgproc are linked into the tests only: imgcodecs as an independent oracle for
# our own codecs, imgproc for the oracles that resize or draw (eqlib reaches imgproc only
# through the eq_imgproc.so plug-in).
target_link_libraries(eq_unit_tests PRIVATE eqapp eqlib eq_dataset eq_warnings GTest::gtest_main
                      opencv_imgproc opencv_imgcodecs)
target_include_directories(eq_unit_tests PRIVATE unit)
if(EQ_PCH)
  target_precompile_headers(eq_unit_tests PRIVATE ${EQ_PCH_HEADERS} <gtest/gtest.h>)
endif()
if(EQ_UNITY)
  # As the library (../CMakeLists.txt): file-local names are specific to their file. Batches of
  # 8, half the library's: with 16 the last of four batches compiled alone on one core for
  # minutes under ASan, while the other core had nothing left to do.
  set_target_properties(eq_unit_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()
target_compile_definitions(eq_unit_tests PRIVATE EQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(EQ_PLUGINS)
  add_dependencies(eq_unit_tests ${EQ_PLUGINS})
endif()
gtest_discover_tests(eq_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Tests that need the TorchScript plug-in eq_torch.so (the torchscript: scorer, eq-fit's
# networks): registered only when the plug-in is built, so that a build without it (the
# sanitizer build, which leaves libtorch out) has no such tests rather than skipped ones. Their
# unit tests are one binary (unit/torchscript_scorer_test.cpp and unit/torch/), their CLI tests
# the scripts of cli/torch/ and cli/eq-score_torchscript.sh; all are labelled torch as well.
if(TARGET eq_torch)
  file(GLOB EQ_TORCH_UNIT_SOURCES CONFIGURE_DEPENDS unit/torch/*_test.cpp)
  add_executable(eq_torch_unit_tests ${EQ_TORCH_UNIT_SOURCES} unit/torchscript_scorer_test.cpp
                 unit/test_support.cpp)
  target_link_libraries(eq_torch_unit_tests PRIVATE eqlib eq_warnings GTest::gtest_main
                        opencv_imgproc opencv_imgcodecs)
  target_include_directories(eq_torch_unit_tests PRIVATE unit)
  target_compile_definitions(eq_torch_unit_tests PRIVATE EQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(eq_torch_unit_tests ${EQ_PLUGINS})
  gtest_discover_tests(eq_torch_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;torch")
endif()

# eq-serve's codecs (lib/eq/serve/), only when eq-serve is built: a binary of their own, as
# eqserve is linked by nothing else.
if(TARGET eqserve)
  file(GLOB EQ_SERVE_UNIT_SOURCES CONFIGURE_DEPENDS unit/serve/*_test.cpp)
  add_executable(eq_serve_unit_tests ${EQ_SERVE_UNIT_SOURCES})
  target_link_libraries(eq_serve_unit_tests PRIVATE eqserve eq_warnings GTest::gtest_main)
  gtest_discover_tests(eq_serve_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endif()

set(EQ_TOOL_ENV
  "EQ_BIN=${CMAKE_BINARY_DIR}"
  "EQ_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  "PATH=${CMAKE_BINARY_DIR}:/usr/local/bin:/usr/bin:/bin")

file(GLOB EQ_CLI_TESTS CONFIGURE_DEPENDS cli/*.sh)
list(FILTER EQ_CLI_TESTS EXCLUDE REGEX "/eq-score_torchscript\\.sh$")
foreach(script ${EQ_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script})
  set_tests_properties(cli.${name} PROPERTIES ENVIRONMENT "${EQ_TOOL_ENV}" LABELS cli TIMEOUT 300
                                    SKIP_RETURN_CODE 77)
endforeach()
if(TARGET eq_torch)
  file(GLOB EQ_TORCH_CLI_TESTS CONFIGURE_DEPENDS cli/torch/*.sh)
  foreach(script ${EQ_TORCH_CLI_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/cli/eq-score_torchscript.sh)
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME cli.${name} COMMAND bash ${script})
    set_tests_properties(cli.${name} PROPERTIES ENVIRONMENT "${EQ_TOOL_ENV}" LABELS "cli;torch"
                                      TIMEOUT 300 SKIP_RETURN_CODE 77)
  endforeach()
endif()

file(GLOB EQ_MAN_PAGES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/man/*.[17])
foreach(page ${EQ_MAN_PAGES})
  get_filename_component(name ${page} NAME)
  add_test(NAME man.lint.${name} COMMAND sh ${CMAKE_SOURCE_DIR}/tests/man/lint.sh ${page})
  if(name STREQUAL "eq-serve.1" AND NOT TARGET eq-serve)
    # eq-serve is optional (CMakeLists.txt): without it its examples are skipped, not failed.
    add_test(NAME man.examples.${name} COMMAND sh -c "echo 'eq-serve was not built: skipped'; exit 77")
  else()
    add_test(NAME man.examples.${name} COMMAND bash ${CMAKE_SOURCE_DIR}/tests/man/run_examples.sh ${page})
  endif()
  set_tests_properties(man.lint.${name} man.examples.${name}
    PROPERTIES ENVIRONMENT "${EQ_TOOL_ENV}" LABELS man TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

file(GLOB EQ_EXAMPLE_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/*.sh)
foreach(script ${EQ_EXAMPLE_SCRIPTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME example.${name} COMMAND bash ${script})
  set_tests_properties(example.${name} PROPERTIES ENVIRONMENT "${EQ_TOOL_ENV}" LABELS example TIMEOUT 600)
endforeach()

# The dependency check: every Python module and program the tests, examples and benchmarks use
# comes from a package scripts/setup-deps installs (tests/deps/check_test_deps.py), and the check
# fails when one does not.
add_test(NAME deps.check_test_deps COMMAND /usr/bin/python3
         ${CMAKE_SOURCE_DIR}/tests/deps/check_test_deps.py ${CMAKE_SOURCE_DIR})
add_test(NAME deps.check_test_deps_catches COMMAND bash
         ${CMAKE_SOURCE_DIR}/tests/deps/check_test_deps_catches.sh)
set_tests_properties(deps.check_test_deps deps.check_test_deps_catches
  PROPERTIES ENVIRONMENT "${EQ_TOOL_ENV}" LABELS deps TIMEOUT 120)
