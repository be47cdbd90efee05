cmake_minimum_required(VERSION 3.25)
project(staircase VERSION 0.1.0 LANGUAGES CXX)

option(STAIRCASE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STAIRCASE_NATIVE "Optimize for the build machine's CPU (-march=native); off for portable binaries" OFF)
option(STAIRCASE_BUILD_CLI "Build the staircase command-line tool" ON)
option(STAIRCASE_BUILD_TESTS "Build the GoogleTest suite (needs the CLI)" ${PROJECT_IS_TOP_LEVEL})
option(STAIRCASE_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(STAIRCASE_FUZZ "Build the libFuzzer targets of the readers (Clang; fuzz/, scripts/run-fuzzers.sh)" OFF)
if(STAIRCASE_BUILD_TESTS AND NOT STAIRCASE_BUILD_CLI)
  message(FATAL_ERROR "STAIRCASE_BUILD_TESTS needs STAIRCASE_BUILD_CLI (the tests run the executable)")
endif()

# A parent project keeps its own build type and language level: the library asks for C++20 on its
# target (target_compile_features), which is what a consumer inherits.
if(PROJECT_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
endif()
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)
# COIN-OR Clp: the linear program of the limit analysis (limit/limit_analysis.cpp).
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)

# SuiteSparse (Debian libsuitesparse-dev ships no CMake config in bookworm): KLU and UMFPACK, the
# sparse LUs of the SEM tangent (2D and 3D), with the orderings they call; SuiteSparseQR (with CHOLMOD), the rank of the
# equilibrium matrix for the force indeterminacy. One interface target for every user.
find_path(SUITESPARSE_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
add_library(staircase_suitesparse INTERFACE)
target_include_directories(staircase_suitesparse INTERFACE ${SUITESPARSE_INCLUDE_DIR})
foreach(lib spqr cholmod umfpack klu btf amd colamd suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY ${lib} REQUIRED)
  target_link_libraries(staircase_suitesparse INTERFACE ${SUITESPARSE_${lib}_LIBRARY})
endforeach()
# Optional: the MPI task farm of `staircase ensemble` (libopenmpi-dev); off with -DSTAIRCASE_MPI=OFF.
option(STAIRCASE_MPI "Build the MPI task farm of staircase ensemble when MPI is found" ON)
if(STAIRCASE_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

# Optional: the Python module (pybind11-dev, python3-numpy) for Debian's /usr/bin/python3; off under
# the sanitizers (an instrumented module needs the sanitizer runtime preloaded into Python).
option(STAIRCASE_PYTHON "Build the Python module when pybind11 and numpy are found" ON)
set(STAIRCASE_WITH_PYTHON OFF)
if(STAIRCASE_PYTHON AND NOT STAIRCASE_SANITIZE AND NOT STAIRCASE_FUZZ)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE STAIRCASE_NUMPY_MISSING
                    OUTPUT_QUIET ERROR_QUIET)
    if(pybind11_FOUND AND STAIRCASE_NUMPY_MISSING EQUAL 0)
      set(STAIRCASE_WITH_PYTHON ON)
    endif()
  endif()
  if(NOT STAIRCASE_WITH_PYTHON)
    message(STATUS "staircase: no Python module (needs python3-dev, pybind11-dev and python3-numpy)")
  endif()
endif()

# One interface target carries warnings and sanitizer flags for every target of ours.
add_library(staircase_options INTERFACE)
# -fno-math-errno -fno-trapping-math: sqrt never sets errno and a select may evaluate both sides, so
# the branch-free contact loop vectorizes (we never read errno nor trap on floating-point exceptions).
# -ffp-contract=off: no multiply-add is fused, so the kernels of every instruction-set level
# (core/multiversion.hpp) give the same bits, as the baseline (which has no FMA) does.
target_compile_options(staircase_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -fno-math-errno -fno-trapping-math
                                                   -ffp-contract=off)
# The internal invariants of core/assert.hpp: on in Debug and RelWithDebInfo (the sanitizer build), off in Release.
target_compile_definitions(staircase_options INTERFACE $<$<CONFIG:Debug,RelWithDebInfo>:STAIRCASE_ASSERTIONS>)
if(STAIRCASE_NATIVE)
  target_compile_options(staircase_options INTERFACE -march=native)
  target_compile_definitions(staircase_options INTERFACE STAIRCASE_NATIVE_BUILD)
endif()
if(STAIRCASE_SANITIZE)
  target_compile_options(staircase_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(staircase_options INTERFACE -fsanitize=address,undefined)
endif()
if(STAIRCASE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "STAIRCASE_FUZZ needs Clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # The library is instrumented for coverage; each fuzz target links libFuzzer's main.
  target_compile_options(staircase_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                                                     -fno-sanitize-recover=undefined)
  target_link_options(staircase_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)
if(STAIRCASE_WITH_PYTHON)
  # The module links the static library: position-independent code, calls kept direct.
  set_target_properties(staircase PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(staircase PRIVATE -fno-semantic-interposition)
endif()
# The test scenes (lattices, gases, probes) of the tests and benchmarks: not part of the library.
add_library(staircase_scenarios INTERFACE)
target_include_directories(staircase_scenarios INTERFACE ${PROJECT_SOURCE_DIR}/scenarios)
if(STAIRCASE_BUILD_CLI)
  add_subdirectory(apps/staircase)
endif()
include(cmake/install.cmake)

if(STAIRCASE_FUZZ)
  add_subdirectory(fuzz)
endif()
if(STAIRCASE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STAIRCASE_WITH_PYTHON)
  add_subdirectory(python)  # after enable_testing: it adds the pytest run
endif()
if(STAIRCASE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
