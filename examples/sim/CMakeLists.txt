# examples/sim: the MuJoCo tabletop (tabletop, a program of the examples, not a tool: not
# installed). Optional: built when Debian's libmujoco-dev (MuJoCo 2.2.2) and EGL (libegl-dev,
# with Mesa's libegl-mesa0 and libgl1-mesa-dri for headless rendering) are found; its tests are
# registered only then, labelled "sim" (not "unit" or "cli", so the sanitizer run skips them).
# Not find_package(mujoco): Debian's mujocoConfig.cmake names /usr/include/libqhull_r/, which
# only libqhull-dev installs, as an include folder of its target (a configure error without it).
find_path(EQ_MUJOCO_INCLUDE mujoco/mujoco.h)
find_library(EQ_MUJOCO_LIBRARY mujoco)
find_path(EQ_EGL_INCLUDE EGL/egl.h)
find_library(EQ_EGL_LIBRARY EGL)
if(NOT (EQ_MUJOCO_INCLUDE AND EQ_MUJOCO_LIBRARY AND EQ_EGL_INCLUDE AND EQ_EGL_LIBRARY))
  message(STATUS "examples/sim (MuJoCo tabletop): not built (apt-get install libmujoco-dev "
                 "libegl-dev libegl-mesa0 libgl1-mesa-dri)")
  return()
endif()
file(STRINGS ${EQ_MUJOCO_INCLUDE}/mujoco/mujoco.h EQ_MUJOCO_VERSION
     REGEX "^#define mjVERSION_HEADER [0-9]+")
string(REGEX REPLACE ".* " "" EQ_MUJOCO_VERSION "${EQ_MUJOCO_VERSION}")
message(STATUS "examples/sim (MuJoCo tabletop): built (MuJoCo header version ${EQ_MUJOCO_VERSION}, EGL)")

add_executable(tabletop main.cpp scene.cpp tabletop.cpp renderer.cpp policy_link.cpp)
target_include_directories(tabletop SYSTEM PRIVATE ${EQ_MUJOCO_INCLUDE} ${EQ_EGL_INCLUDE})
target_link_libraries(tabletop PRIVATE eqlib eq_warnings ${EQ_MUJOCO_LIBRARY} ${EQ_EGL_LIBRARY}
                      CLI11::CLI11 opencv_imgcodecs)
# Beside the tools, so that EQ_BIN finds it as it finds them.
set_target_properties(tabletop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(tools tabletop)

if(EQ_BUILD_TESTS)
  set(EQ_SIM_TEST_ENV
    "EQ_BIN=${CMAKE_BINARY_DIR}"
    "EQ_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    "PATH=${CMAKE_BINARY_DIR}:/usr/local/bin:/usr/bin:/bin")
  file(GLOB EQ_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.sh)
  foreach(script ${EQ_SIM_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME sim.${name} COMMAND bash ${script})
    set_tests_properties(sim.${name} PROPERTIES ENVIRONMENT "${EQ_SIM_TEST_ENV}" LABELS sim
                         TIMEOUT 600 SKIP_RETURN_CODE 77)
  endforeach()
endif()
