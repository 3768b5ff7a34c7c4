cmake_minimum_required(VERSION 3.22)
project(eq-tools VERSION 0.1.0 LANGUAGES CXX)

# eq-tools: one static library (lib/), one thin binary per tool (tools/), man pages (man/).
# Options: EQ_WERROR turns warnings into errors; EQ_SANITIZE builds with ASan + UBSan.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(EQ_WERROR "Treat warnings as errors" OFF)
option(EQ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EQ_BUILD_TESTS "Build the unit tests" ON)
option(EQ_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
option(EQ_BUILD_BENCH "Build the Google Benchmark kernels of bench/ (when libbenchmark is there)" ON)
option(EQ_PCH "Precompile the heavy third-party headers (OpenCV, Eigen, nlohmann-json)" ON)
# A unity build compiles the library's sources in batches of at most EQ_UNITY_BATCH files of one
# folder, each batch one translation unit: a fresh build (make check, make demo, CI) parses the
# heavy headers a few times instead of ninety. Turn it off while editing the library, where it rebuilds a whole batch for one
# file. Its rule for the sources: names in anonymous namespaces are specific to their file.
option(EQ_UNITY "Build the library as a unity build (batches of EQ_UNITY_BATCH sources)" ON)
set(EQ_UNITY_BATCH 16 CACHE STRING "Sources per unity batch of the library")

include(GNUInstallDirs)

# Only core is linked into the tools: imgcodecs pulls in ~140 shared libraries and costs
# 150-220 ms of start-up (shared/reference/platform-notes.md), imgproc about 7 ms. Formats our own
# codecs do not cover reach imgcodecs, and turns off the pixel grid and ONNX pre-processing reach
# imgproc, through small plug-ins that are loaded on first use (lib/eq/plugin/).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
# libdeflate compresses eq-tools' default PNG encoding (lib/eq/io/png.cpp); no CMake package in
# Debian 12's 1.14, so by pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(Threads REQUIRED)

add_library(eq_warnings INTERFACE)
target_compile_options(eq_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                             -Wno-sign-conversion)
if(EQ_WERROR)
  # GCC 12 reports false -Warray-bounds in libstdc++'s own std::string copies at -O2 (GCC bug
  # 105651); they stay warnings.
  target_compile_options(eq_warnings INTERFACE -Werror -Wno-error=array-bounds)
endif()
if(EQ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

set(EQ_PLUGIN_DIR "${CMAKE_INSTALL_LIBDIR}/eq-tools")

file(GLOB_RECURSE EQ_LIB_SOURCES CONFIGURE_DEPENDS lib/eq/*.cpp)
list(FILTER EQ_LIB_SOURCES EXCLUDE REGEX "^${CMAKE_SOURCE_DIR}/lib/eq/(plugin|dataset|serve|app)/")
add_library(eqlib STATIC ${EQ_LIB_SOURCES})
target_include_directories(eqlib PUBLIC lib)
target_compile_definitions(eqlib PRIVATE
  EQ_PLUGIN_BUILD_DIR="${CMAKE_BINARY_DIR}/plugins"
  EQ_PLUGIN_INSTALL_DIR="${CMAKE_INSTALL_PREFIX}/${EQ_PLUGIN_DIR}")
target_link_libraries(eqlib
  PUBLIC opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE eq_warnings PNG::PNG JPEG::JPEG PkgConfig::LIBDEFLATE Threads::Threads ${CMAKE_DL_LIBS})
# Third-party headers only: our own headers stay out, so a missing include still fails to build
# with EQ_PCH=OFF.
set(EQ_PCH_HEADERS <opencv2/core.hpp> <opencv2/imgproc.hpp> <nlohmann/json.hpp> <Eigen/Dense>
                   <string> <vector> <filesystem> <functional> <optional>)
if(EQ_PCH)
  target_precompile_headers(eqlib PRIVATE ${EQ_PCH_HEADERS})
endif()
if(EQ_UNITY)
  # Batches never span two folders of lib/eq/: a tool links only the objects of libeqlib.a it
  # uses, and a batch is one object, so a batch that mixed folders would pull one folder's code
  # into tools that use only the other (check/'s audits, or process/'s child processes, into
  # every tool).
  # Per folder: ceil(n / EQ_UNITY_BATCH) batches of about equal size.
  foreach(pass count assign)
    foreach(source ${EQ_LIB_SOURCES})
      file(RELATIVE_PATH folder ${CMAKE_SOURCE_DIR}/lib ${source})
      get_filename_component(folder ${folder} DIRECTORY)
      string(MAKE_C_IDENTIFIER "${folder}" folder)
      if(pass STREQUAL "count")
        math(EXPR eq_unity_n_${folder} "0${eq_unity_n_${folder}} + 1")
        set(eq_unity_i_${folder} 0)
      else()
        math(EXPR batches "(${eq_unity_n_${folder}} + ${EQ_UNITY_BATCH} - 1) / ${EQ_UNITY_BATCH}")
        math(EXPR batch "${eq_unity_i_${folder}} * ${batches} / ${eq_unity_n_${folder}}")
        math(EXPR eq_unity_i_${folder} "${eq_unity_i_${folder}} + 1")
        set_source_files_properties(${source} PROPERTIES UNITY_GROUP "${folder}_${batch}")
      endif()
    endforeach()
  endforeach()
  # The command scorer (eq-check's, which runs child processes through process/) is an object of
  # its own, so that the other tools' scorer batch does not pull process/ in.
  set_source_files_properties(lib/eq/score/command_scorer.cpp PROPERTIES UNITY_GROUP "score_command")
  set_target_properties(eqlib PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
endif()

# The application layer (lib/eq/app/): each tool's command line, options and run, over eqlib.
# CLI11 is PRIVATE to it: the headers a tool's main includes (app/<tool>.hpp) do not include
# CLI11, and nothing in eqlib does. Not a unity build: each tool's source stays its own object,
# so a tool links only its own front end (eq-check's, which draws contact sheets with imgproc,
# reaches no other tool). app/dataset.cpp and app/serve.cpp are compiled into eq-dataset and
# eq-serve, with their formats' and protocols' libraries.
file(GLOB EQ_APP_SOURCES CONFIGURE_DEPENDS lib/eq/app/*.cpp)
list(FILTER EQ_APP_SOURCES EXCLUDE REGEX "/(dataset|serve)\\.cpp$")
add_library(eqapp STATIC ${EQ_APP_SOURCES})
target_compile_definitions(eqapp PRIVATE EQ_VERSION="${PROJECT_VERSION}")
target_link_libraries(eqapp PUBLIC eqlib PRIVATE CLI11::CLI11 eq_warnings)
if(EQ_PCH)
  target_precompile_headers(eqapp PRIVATE ${EQ_PCH_HEADERS})
endif()

# Plug-ins: shared objects loaded with dlopen only when a tool needs them, so that a tool pays
# for imgcodecs or dnn (and their ~140 shared libraries) only when it uses them.
file(GLOB EQ_PLUGIN_SOURCES CONFIGURE_DEPENDS lib/eq/plugin/*.cpp)
list(FILTER EQ_PLUGIN_SOURCES EXCLUDE REGEX "/eq_(torch|datasets)\\.cpp$")  # below
foreach(src ${EQ_PLUGIN_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_library(${name} MODULE ${src})
  set_target_properties(${name} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/plugins")
  target_include_directories(${name} PRIVATE lib)
  # eq_<module>.cpp wraps opencv_<module> (eq_imgcodecs, eq_dnn) and links only that module.
  string(REGEX REPLACE "^eq_" "opencv_" opencv_module ${name})
  target_link_libraries(${name} PRIVATE eq_warnings opencv_core opencv_imgproc ${opencv_module})
  install(TARGETS ${name} LIBRARY DESTINATION ${EQ_PLUGIN_DIR})
  list(APPEND EQ_PLUGINS ${name})
endforeach()

# The TorchScript plug-in, eq_torch.so: libtorch (Debian's libtorch-dev) behind torch_abi.hpp.
# Optional: without libtorch (or with EQ_TORCH=OFF) it is not built, torchscript: scorers say so
# and their tests exit 77. Left out of the sanitizer build: libtorch is not instrumented, its
# OpenMP pool and static state give LeakSanitizer reports that are not ours, and its headers
# would double the build's time for one translation unit.
set(EQ_TORCH AUTO CACHE STRING "Build the TorchScript plug-in: AUTO (when libtorch is found), ON or OFF")
if(NOT EQ_TORCH STREQUAL "OFF" AND NOT EQ_SANITIZE)
  find_package(Torch QUIET)
  if(Torch_FOUND)
    # lib/eq/plugin/torch/: the networks eq_torch_train builds and its training loop.
    file(GLOB EQ_TORCH_SOURCES CONFIGURE_DEPENDS lib/eq/plugin/torch/*.cpp)
    add_library(eq_torch MODULE lib/eq/plugin/eq_torch.cpp ${EQ_TORCH_SOURCES})
    set_target_properties(eq_torch PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/plugins")
    target_include_directories(eq_torch PRIVATE lib)
    # libtorch's headers are not -Wshadow/-Wconversion clean: they are system headers here.
    target_include_directories(eq_torch SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
    target_link_libraries(eq_torch PRIVATE eq_warnings ${TORCH_LIBRARIES})
    install(TARGETS eq_torch LIBRARY DESTINATION ${EQ_PLUGIN_DIR})
    list(APPEND EQ_PLUGINS eq_torch)
    message(STATUS "TorchScript plug-in: built (libtorch ${Torch_VERSION})")
  elseif(EQ_TORCH STREQUAL "ON")
    message(FATAL_ERROR "EQ_TORCH=ON but libtorch was not found (install libtorch-dev)")
  else()
    message(STATUS "TorchScript plug-in: not built (libtorch not found; apt-get install libtorch-dev)")
  endif()
endif()

# One binary per tools/eq-*.cpp, each linking eqapp and through it eqlib (OpenCV core; no
# imgproc, imgcodecs or dnn: those are plug-ins, loaded when a frame needs them).
file(GLOB EQ_TOOL_SOURCES CONFIGURE_DEPENDS tools/eq-*.cpp)
list(FILTER EQ_TOOL_SOURCES EXCLUDE REGEX "/eq-(dataset|serve)\\.cpp$")  # built below
foreach(src ${EQ_TOOL_SOURCES})
  get_filename_component(tool ${src} NAME_WE)
  add_executable(${tool} ${src})
  target_link_libraries(${tool} PRIVATE eqapp eq_warnings)
  if(EQ_PLUGINS)
    add_dependencies(${tool} ${EQ_PLUGINS})
  endif()
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  list(APPEND EQ_TOOLS ${tool})
endforeach()
# eq-dataset (lib/eq/dataset/, eq-dataset(1)): datasets in their own formats. The format-free
# part (TFRecord framing, CRC-32C, the step canonicalizer, the file loop) is the static library
# eq_dataset, which the unit tests link too. Each format's third-party library is linked into
# eq-dataset alone, never into eqlib: protobuf for rlds (the tf.train.Example schema files of
# lib/eq/dataset/proto/, compiled by protoc at build time), libhdf5's C API for hdf5, each in
# one translation unit (rlds.cpp, hdf5.cpp). A format whose library is missing
# is left out of the build (eq-dataset --list-formats), and its tests exit 77.
file(GLOB EQ_DATASET_SOURCES CONFIGURE_DEPENDS lib/eq/dataset/*.cpp)
list(FILTER EQ_DATASET_SOURCES EXCLUDE REGEX "/(rlds|hdf5)(_images|_handle)?\\.cpp$")
add_library(eq_dataset STATIC ${EQ_DATASET_SOURCES})
target_link_libraries(eq_dataset PUBLIC eqlib PRIVATE eq_warnings)
add_executable(eq-dataset tools/eq-dataset.cpp lib/eq/app/dataset.cpp)
target_link_libraries(eq-dataset PRIVATE eq_dataset eqapp CLI11::CLI11 eq_warnings)
find_package(Protobuf 3 QUIET)
if(Protobuf_FOUND AND Protobuf_PROTOC_EXECUTABLE)
  # protoc writes build/proto/tensorflow/core/example/*.pb.{h,cc}; the generated code is
  # compiled without our warnings and included as a system header.
  set(EQ_PROTO_IN ${CMAKE_SOURCE_DIR}/lib/eq/dataset/proto)
  set(EQ_PROTO_OUT ${CMAKE_BINARY_DIR}/proto)
  set(EQ_PROTOS ${EQ_PROTO_IN}/tensorflow/core/example/feature.proto
                ${EQ_PROTO_IN}/tensorflow/core/example/example.proto)
  set(EQ_PROTO_SOURCES ${EQ_PROTO_OUT}/tensorflow/core/example/feature.pb.cc
                       ${EQ_PROTO_OUT}/tensorflow/core/example/example.pb.cc)
  add_custom_command(
    OUTPUT ${EQ_PROTO_SOURCES} ${EQ_PROTO_OUT}/tensorflow/core/example/feature.pb.h
           ${EQ_PROTO_OUT}/tensorflow/core/example/example.pb.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${EQ_PROTO_OUT}
    COMMAND ${Protobuf_PROTOC_EXECUTABLE} --cpp_out=${EQ_PROTO_OUT} -I ${EQ_PROTO_IN} ${EQ_PROTOS}
    DEPENDS ${EQ_PROTOS}
    COMMENT "protoc: the tf.train.Example schema")
  add_library(eq_dataset_proto STATIC ${EQ_PROTO_SOURCES})
  target_include_directories(eq_dataset_proto SYSTEM PUBLIC ${EQ_PROTO_OUT})
  target_link_libraries(eq_dataset_proto PUBLIC protobuf::libprotobuf)
  # Position-independent: the dataset plug-in (below) links it too.
  set_target_properties(eq_dataset_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(eq-dataset PRIVATE lib/eq/dataset/rlds.cpp lib/eq/dataset/rlds_images.cpp)
  target_link_libraries(eq-dataset PRIVATE eq_dataset_proto)
  target_compile_definitions(eq-dataset PRIVATE EQ_DATASET_RLDS)
  message(STATUS "eq-dataset rlds: built (protobuf ${Protobuf_VERSION})")
else()
  message(STATUS "eq-dataset rlds: not built (apt-get install libprotobuf-dev protobuf-compiler)")
endif()
# By pkg-config: CMake's FindHDF5 needs the C language, which this project does not enable.
pkg_check_modules(EQ_HDF5 QUIET IMPORTED_TARGET hdf5-serial)
if(NOT EQ_HDF5_FOUND)
  pkg_check_modules(EQ_HDF5 QUIET IMPORTED_TARGET hdf5)
endif()
if(EQ_HDF5_FOUND)
  target_sources(eq-dataset PRIVATE lib/eq/dataset/hdf5.cpp lib/eq/dataset/hdf5_handle.cpp
                                    lib/eq/dataset/hdf5_images.cpp)
  # Its headers are system headers here (-isystem), like protobuf's.
  target_include_directories(eq-dataset SYSTEM PRIVATE ${EQ_HDF5_INCLUDE_DIRS})
  target_compile_definitions(eq-dataset PRIVATE EQ_DATASET_HDF5)
  target_link_libraries(eq-dataset PRIVATE PkgConfig::EQ_HDF5)
  message(STATUS "eq-dataset hdf5: built (libhdf5 ${EQ_HDF5_VERSION})")
else()
  message(STATUS "eq-dataset hdf5: not built (apt-get install libhdf5-dev)")
endif()
# The dataset plug-in eq_datasets.so (lib/eq/plugin/dataset_abi.hpp): the step readers of
# hdf5_images.cpp and rlds_images.cpp, eq-dataset's own, for eq-fit --dataset, which would
# otherwise pay libhdf5's and protobuf's ~35 shared libraries (about 20 ms) at every start.
# Built with the formats whose libraries were found; the few eqlib sources the readers use are
# compiled into it (a plug-in links no static library of ours).
if(EQ_HDF5_FOUND OR TARGET eq_dataset_proto)
  add_library(eq_datasets MODULE lib/eq/plugin/eq_datasets.cpp lib/eq/error.cpp)
  set_target_properties(eq_datasets PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/plugins")
  target_include_directories(eq_datasets PRIVATE lib)
  target_link_libraries(eq_datasets PRIVATE eq_warnings opencv_core)
  if(TARGET eq_dataset_proto)
    target_sources(eq_datasets PRIVATE lib/eq/dataset/rlds_images.cpp lib/eq/dataset/tfrecord.cpp
                                       lib/eq/dataset/crc32c.cpp lib/eq/io/atomic_file.cpp)
    target_compile_definitions(eq_datasets PRIVATE EQ_DATASET_RLDS)
    target_link_libraries(eq_datasets PRIVATE eq_dataset_proto)
  endif()
  if(EQ_HDF5_FOUND)
    target_sources(eq_datasets PRIVATE lib/eq/dataset/hdf5_handle.cpp lib/eq/dataset/hdf5_images.cpp)
    target_include_directories(eq_datasets SYSTEM PRIVATE ${EQ_HDF5_INCLUDE_DIRS})
    target_compile_definitions(eq_datasets PRIVATE EQ_DATASET_HDF5)
    target_link_libraries(eq_datasets PRIVATE PkgConfig::EQ_HDF5)
  endif()
  install(TARGETS eq_datasets LIBRARY DESTINATION ${EQ_PLUGIN_DIR})
  list(APPEND EQ_PLUGINS eq_datasets)
  add_dependencies(eq-fit eq_datasets)
endif()
if(EQ_PLUGINS)
  add_dependencies(eq-dataset ${EQ_PLUGINS})
endif()
install(TARGETS eq-dataset RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
list(APPEND EQ_TOOLS eq-dataset)
# eq-serve, the policy-server proxy: lib/eq/serve/ compiled into its own library that only
# eq-serve links, so the HTTP, websocket, TLS and msgpack libraries reach no other tool.
# Optional: without Debian's libcpp-httplib-dev, libssl-dev (base64, SHA-1, TLS to wss://
# upstreams), libasio-dev (the websocket relay, RFC 6455 written in lib/eq/serve/) and
# libmsgpack-cxx-dev it is not built and its tests exit 77.
set(EQ_SERVE AUTO CACHE STRING "Build eq-serve: AUTO (when its libraries are found), ON or OFF")
if(NOT EQ_SERVE STREQUAL "OFF")
  pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
  find_package(OpenSSL QUIET COMPONENTS Crypto SSL)
  find_package(msgpack QUIET CONFIG)
  find_path(EQ_ASIO_INCLUDE asio.hpp)
  if(HTTPLIB_FOUND AND OpenSSL_FOUND AND TARGET msgpackc-cxx AND EQ_ASIO_INCLUDE)
    file(GLOB EQ_SERVE_SOURCES CONFIGURE_DEPENDS lib/eq/serve/*.cpp)
    add_library(eqserve STATIC ${EQ_SERVE_SOURCES})
    target_include_directories(eqserve SYSTEM PUBLIC ${EQ_ASIO_INCLUDE})
    # asio picks std::aligned_alloc or operator new for its handlers by whether libstdc++'s
    # config was seen before its own (translation units differ), then frees with the other:
    # one allocator everywhere (AddressSanitizer reported the mismatch).
    target_compile_definitions(eqserve PUBLIC ASIO_STANDALONE ASIO_NO_DEPRECATED
                                              ASIO_DISABLE_STD_ALIGNED_ALLOC)
    target_link_libraries(eqserve PUBLIC eqlib OpenSSL::SSL OpenSSL::Crypto PRIVATE eq_warnings
                          PkgConfig::HTTPLIB msgpackc-cxx Threads::Threads)
    add_executable(eq-serve tools/eq-serve.cpp lib/eq/app/serve.cpp)
    target_link_libraries(eq-serve PRIVATE eqserve eqapp CLI11::CLI11 eq_warnings)
    if(EQ_PLUGINS)
      add_dependencies(eq-serve ${EQ_PLUGINS})
    endif()
    install(TARGETS eq-serve RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    list(APPEND EQ_TOOLS eq-serve)
    message(STATUS "eq-serve: built (cpp-httplib ${HTTPLIB_VERSION}, asio, OpenSSL, msgpack-cxx)")
  elseif(EQ_SERVE STREQUAL "ON")
    message(FATAL_ERROR "EQ_SERVE=ON but a library is missing (install libcpp-httplib-dev "
                        "libssl-dev libasio-dev libmsgpack-cxx-dev)")
  else()
    message(STATUS "eq-serve: not built (apt-get install libcpp-httplib-dev libssl-dev "
                   "libasio-dev libmsgpack-cxx-dev)")
  endif()
endif()

# `cmake --build build --target tools`: the tools and plug-ins only, no unit tests or bench
# kernels (what `make demo` builds).
add_custom_target(tools)
add_dependencies(tools ${EQ_TOOLS} ${EQ_PLUGINS})

file(GLOB EQ_MAN1 man/*.1)
file(GLOB EQ_MAN7 man/*.7)
install(FILES ${EQ_MAN1} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${EQ_MAN7} DESTINATION ${CMAKE_INSTALL_MANDIR}/man7)

if(EQ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The MuJoCo tabletop of examples/sim, when MuJoCo and EGL are found (its CMakeLists.txt).
add_subdirectory(examples/sim)

if(EQ_FUZZ AND EXISTS "${CMAKE_SOURCE_DIR}/tests/fuzz/CMakeLists.txt")
  add_subdirectory(tests/fuzz)
endif()

find_package(benchmark QUIET)
if(EQ_BUILD_BENCH AND benchmark_FOUND AND EXISTS "${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
