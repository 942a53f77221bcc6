cmake_minimum_required(VERSION 3.20)
project(Specula VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SPECULA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SPECULA_BUILD_GUI "Build the ImGui workbench" ON)
option(SPECULA_BUILD_BENCH "Build the Google Benchmark microbenchmarks" ON)
option(SPECULA_BUILD_PYTHON "Build the Python module when pybind11 is found" ON)
# The collection of real models the tests also load (OpenSceneGraph-Data and
# everyday OBJ/PLY files, not part of this repository). Taken from the
# environment at configure time; tests that need it skip, saying so, where it
# is not given, and fail in CI (SPECULA_CI=1).
set(SPECULA_MODELS_DIR "$ENV{SPECULA_MODELS_DIR}" CACHE PATH "Folder of external models for the tests")

find_package(PkgConfig REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)  # its CMake config names /usr/include/opencv4
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# The loader worker's seccomp filter (core/scene/sandbox.cpp).
pkg_check_modules(SECCOMP REQUIRED IMPORTED_TARGET libseccomp)
pkg_check_modules(OSG REQUIRED IMPORTED_TARGET
  openscenegraph-osg openscenegraph-osgDB openscenegraph-osgUtil openscenegraph-osgGA)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# ---- Python: the module (python/, when pybind11 is found) and the interpreter
# `--plot` runs the plot helpers with. Debian's interpreter is the one with
# python3-numpy/-matplotlib/-pytest and pybind11-dev; another python3 earlier
# on PATH (pyenv, a venv) is passed over unless named with -DPython3_EXECUTABLE.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the module, the plots and pytest")
endif()
set(SPECULA_PYTHON_MODULE OFF)
# Not in the sanitizer builds: an instrumented extension needs the sanitizer's
# runtime preloaded into python3; the engine code it wraps runs instrumented
# in the C++ suite there.
if(SPECULA_BUILD_PYTHON AND NOT SPECULA_SANITIZE)
  find_package(Python3 COMPONENTS Interpreter Development)
  if(Python3_Development_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(pybind11_FOUND)
    set(SPECULA_PYTHON_MODULE ON)
    # The engine's static libraries are linked into the extension module.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  elseif("$ENV{SPECULA_CI}" STREQUAL "1")
    # CI runs the Python tests: a missing prerequisite fails, as the tests' own do.
    message(FATAL_ERROR "Python module: pybind11-dev or python3-dev not found (SPECULA_CI=1; scripts/setup.sh installs them)")
  else()
    message(STATUS "Python module: not built (pybind11-dev or python3-dev not found)")
  endif()
else()
  find_package(Python3 COMPONENTS Interpreter)
endif()

# ---- hardening builds (scripts/ci_hardening.sh) ---------------------------
# SPECULA_SANITIZE=address,undefined or thread instruments everything built
# here (Debian's OSG, Embree and TBB stay uninstrumented). SPECULA_BUILD_FUZZ
# adds the libFuzzer target tests/fuzz/fuzz_load.cpp (clang only).
set(SPECULA_SANITIZE "" CACHE STRING "Sanitizers to build with: address,undefined | thread | (empty)")
option(SPECULA_BUILD_FUZZ "Build the libFuzzer target specula_fuzz_load (clang only)" OFF)
if(SPECULA_SANITIZE)
  # Line tables (-g1) are all a sanitizer's stack trace needs, and -O1 keeps
  # the instrumented build quick on CI's two cores: these builds check
  # correctness, not speed.
  add_compile_options(-fsanitize=${SPECULA_SANITIZE} -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${SPECULA_SANITIZE})
  string(REPLACE "-O3" "-O1" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
endif()
if(SPECULA_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPECULA_BUILD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# ---- the mutation check (scripts/mutants.sh) -------------------------------
# SPECULA_MUTANTS compiles the deliberate bugs of core/base/mutant.h in, each
# switched on by the environment variable SPECULA_MUTANT=name; off, they are
# the constant false.
option(SPECULA_MUTANTS "Build the env-switched deliberate bugs for scripts/mutants.sh" OFF)
if(SPECULA_MUTANTS)
  add_compile_definitions(SPECULA_MUTANTS=1)
endif()

# ---- the layer check: an include that climbs a layer fails the build ----
file(GLOB_RECURSE SPECULA_LAYERED_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/core/*.h ${CMAKE_SOURCE_DIR}/core/*.cpp ${CMAKE_SOURCE_DIR}/eval/*.h ${CMAKE_SOURCE_DIR}/eval/*.cpp
  ${CMAKE_SOURCE_DIR}/dist/*.h ${CMAKE_SOURCE_DIR}/dist/*.cpp
  ${CMAKE_SOURCE_DIR}/glview/*.h ${CMAKE_SOURCE_DIR}/glview/*.cpp
  ${CMAKE_SOURCE_DIR}/app/*.h ${CMAKE_SOURCE_DIR}/app/*.cpp ${CMAKE_SOURCE_DIR}/panels/*.h ${CMAKE_SOURCE_DIR}/panels/*.cpp
  ${CMAKE_SOURCE_DIR}/bench/*.cpp ${CMAKE_SOURCE_DIR}/python/src/*.cpp)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/layers.stamp
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -DSTAMP=${CMAKE_BINARY_DIR}/layers.stamp
          -P ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake ${SPECULA_LAYERED_SOURCES}
  COMMENT "Checking the layers' includes")
add_custom_target(specula_layers ALL DEPENDS ${CMAKE_BINARY_DIR}/layers.stamp)

# ---- the engine (core/, one library per layer) and evaluation (eval/) ----
add_subdirectory(core)
add_subdirectory(eval)
add_subdirectory(dist)
add_dependencies(specula_base specula_layers)

# ---- the CLI (and, when built, the workbench) ---------------------------
file(GLOB SPECULA_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/app/cli/*.cpp)
add_executable(specula ${CMAKE_SOURCE_DIR}/app/main.cpp ${SPECULA_CLI_SOURCES})
target_link_libraries(specula PRIVATE specula_core specula_eval specula_dist)
# `--plot` runs python/specula/plot.py with this interpreter (app/cli/plot_out.cpp).
target_compile_definitions(specula PRIVATE SPECULA_PYTHON="${Python3_EXECUTABLE}"
  SPECULA_PLOT_SCRIPT="${CMAKE_SOURCE_DIR}/python/specula/plot.py")

# ---- the generator of the bundled scenes --------------------------------
add_executable(specula_make_scenes ${CMAKE_SOURCE_DIR}/scenes/generator/make_scenes.cpp)
target_link_libraries(specula_make_scenes PRIVATE PkgConfig::OSG)
# The scale study's scenes: N transforms over one shared mesh (scripts/scale_study.py).
add_executable(specula_make_instanced ${CMAKE_SOURCE_DIR}/scenes/generator/make_instanced.cpp)
target_link_libraries(specula_make_instanced PRIVATE PkgConfig::OSG)
# Bytes per unique triangle, Specula's against a bare Embree build of the same scene.
add_executable(specula_embree_memory ${CMAKE_SOURCE_DIR}/bench/embree_memory.cpp)
target_link_libraries(specula_embree_memory PRIVATE specula_core embree nlohmann_json::nlohmann_json)
# A scene without one of its GL features, for benches of what each costs (scripts/feature_costs.sh).
add_executable(specula_feature_strip ${CMAKE_SOURCE_DIR}/bench/feature_strip_main.cpp)
target_link_libraries(specula_feature_strip PRIVATE specula_eval)

# ---- the workbench: ImGui + GLFW + osgViewer (app/gui, panels) ----------
# A separate static library linked into `specula`, so the CLI still builds
# with -DSPECULA_BUILD_GUI=OFF (then `specula gui` says so and exits).
if(SPECULA_BUILD_GUI)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
  pkg_check_modules(OSGVIEWER REQUIRED IMPORTED_TARGET openscenegraph-osgViewer openscenegraph-osgGA)
  find_package(OpenGL REQUIRED)
  # The GL reference renderer (glview/): OSG's own pipeline drawing offscreen,
  # shared by the workbench's GL view and `specula compare-gl`.
  add_library(specula_glview STATIC
    ${CMAKE_SOURCE_DIR}/glview/gl_context.cpp ${CMAKE_SOURCE_DIR}/glview/gl_reference.cpp
    ${CMAKE_SOURCE_DIR}/glview/gl_scene_view.cpp)
  target_link_libraries(specula_glview PUBLIC specula_core PkgConfig::GLFW PkgConfig::OSGVIEWER OpenGL::GL)
  target_link_libraries(specula PRIVATE specula_glview)
  target_compile_definitions(specula PRIVATE SPECULA_HAVE_GLVIEW)
  file(GLOB SPECULA_GUI_SOURCES CONFIGURE_DEPENDS
    ${CMAKE_SOURCE_DIR}/app/gui/*.cpp ${CMAKE_SOURCE_DIR}/panels/*.cpp)
  add_library(specula_gui STATIC ${SPECULA_GUI_SOURCES})
  target_link_libraries(specula_gui
    PUBLIC specula_core specula_eval specula_glview PkgConfig::IMGUI PkgConfig::GLFW PkgConfig::OSGVIEWER OpenGL::GL)
  target_compile_definitions(specula_gui PRIVATE SPECULA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(specula PRIVATE specula_gui)
  target_compile_definitions(specula PRIVATE SPECULA_HAVE_GUI)
endif()

if(SPECULA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- the Python module: build/python/specula (PYTHONPATH=build/python) ----
if(SPECULA_PYTHON_MODULE)
  add_subdirectory(python)
endif()

if(SPECULA_BUILD_GUI AND SPECULA_BUILD_TESTS)
  add_subdirectory(tests/gui)
endif()

if(SPECULA_BUILD_FUZZ)
  add_executable(specula_fuzz_load ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_load.cpp)
  target_link_libraries(specula_fuzz_load PRIVATE specula_core)
  target_link_options(specula_fuzz_load PRIVATE -fsanitize=fuzzer)
  add_executable(specula_fuzz_scene ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_scene.cpp
                                    ${CMAKE_SOURCE_DIR}/tests/fuzz/scene_builder.cpp)
  target_include_directories(specula_fuzz_scene PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(specula_fuzz_scene PRIVATE specula_core)
  target_link_options(specula_fuzz_scene PRIVATE -fsanitize=fuzzer)
endif()

# ---- Google Benchmark microbenchmarks of the hot paths (bench/) ----------
if(SPECULA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(specula_microbench ${CMAKE_SOURCE_DIR}/bench/microbench.cpp)
  target_link_libraries(specula_microbench PRIVATE specula_core specula_eval benchmark::benchmark)
  target_compile_definitions(specula_microbench PRIVATE SPECULA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
