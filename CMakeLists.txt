# qloss: a dependency-light C++ engine for point-cloud auto-encoders trained with the quadric loss.
# One static library per folder (core -> nn -> geometry -> losses -> tools) and the `qloss` binary.
cmake_minimum_required(VERSION 3.25)
project(qloss VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QLOSS_STATIC "Link the qloss binary fully statically" ON)
option(QLOSS_NATIVE "Compile for this machine's CPU (-march=native)" ON)
option(QLOSS_TESTS "Build the doctest suites" ON)
option(QLOSS_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; everything with ASan + UBSan)" OFF)
option(QLOSS_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (implies QLOSS_STATIC=OFF)" OFF)
set(QLOSS_MPI AUTO CACHE STRING "Build qloss-mpi, data-parallel training over MPI (tools/mpi/): AUTO (when MPI is found), ON or OFF")
set_property(CACHE QLOSS_MPI PROPERTY STRINGS AUTO ON OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# OpenMP through the compiler flag alone (not OpenMP::OpenMP_CXX, which names libgomp.so), so that
# a -static link picks libgomp.a.
add_library(qloss_openmp INTERFACE)
separate_arguments(QLOSS_OPENMP_FLAGS UNIX_COMMAND "${OpenMP_CXX_FLAGS}")
target_compile_options(qloss_openmp INTERFACE ${QLOSS_OPENMP_FLAGS})
target_link_options(qloss_openmp INTERFACE ${QLOSS_OPENMP_FLAGS})

# Eigen's own threading is off: all parallelism is our OpenMP loops with fixed-size chunks. (The
# model's products are core/gemm.h's own (core/matmul.cpp, core/fast/gemm_kernel.cpp); Eigen's are the tools' and geometry's.)
# EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=0: every Eigen product goes through its blocked kernel, never its
# coefficient-based path for tiny sizes (K + M + N < 20), which vectorises from the destination's
# first aligned element: there a value's rounding followed its address, so one shape's product
# inside a batch and the same product alone (a data-parallel shard) differed in the last bit.
add_compile_definitions(EIGEN_DONT_PARALLELIZE EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=0 QLOSS_VERSION="${PROJECT_VERSION}")
# -Wmaybe-uninitialized: GCC 12 false positives inside Eigen's AVX-512 kernels.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-maybe-uninitialized)
# -fno-math-errno: sqrt, exp, ... never set errno (nothing reads it after a math call), which lets
# loops with std::sqrt vectorise (Adam). Results are unchanged: IEEE operations round the same in
# every lane.
add_compile_options(-fno-math-errno)
# -ffp-contract=off: no fused multiply-add the source does not write (std::fma, Eigen's kernels).
# GCC's default for C++ — even with -std=c++20 — is to fuse a * b + c where its optimiser finds it,
# so a result's bits would depend on inlining and vectorisation choices (a vector loop and its
# scalar tail could round differently); with it off, every expression rounds as written.
add_compile_options(-ffp-contract=off)
# -fno-trapping-math: floating-point operations raise no traps the program looks at (nothing reads
# the exception flags), so a select like `v > 0 ? v : v * slope` may compute both sides in vector
# lanes; with the default GCC keeps such loops scalar (the EdgeConv max, the kNN pass). Values are
# unchanged: it licenses no reassociation and no change of rounding.
add_compile_options(-fno-trapping-math)
if(QLOSS_NATIVE)
  add_compile_options(-march=native)
endif()
# Fuzzing (tests/fuzz/README.md): every library gets coverage instrumentation and the address and
# undefined-behaviour sanitizers (any UB aborts); the fuzz_* binaries link libFuzzer's main.
if(QLOSS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "QLOSS_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ -DQLOSS_FUZZ=ON")
  endif()
  set(QLOSS_STATIC OFF)  # the sanitizer runtimes do not link statically
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()
# The sanitizer build (.ci/run's second build): any UB aborts the test that hit it. The sanitizer
# runtimes link only dynamically, so QLOSS_STATIC is off (and its ctest not registered) here.
if(QLOSS_SANITIZE)
  set(QLOSS_STATIC OFF)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# qloss-mpi: ON requires MPI; AUTO builds it when find_package finds MPI's C++ side, but not in the
# sanitizer and fuzzing builds (Open MPI's own allocations at exit would read as leaks).
set(QLOSS_BUILD_MPI OFF)
if(QLOSS_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(QLOSS_BUILD_MPI ON)
elseif(QLOSS_MPI STREQUAL "AUTO" AND NOT QLOSS_SANITIZE AND NOT QLOSS_FUZZ)
  find_package(MPI QUIET COMPONENTS CXX)
  set(QLOSS_BUILD_MPI ${MPI_CXX_FOUND})
elseif(NOT QLOSS_MPI STREQUAL "OFF" AND NOT QLOSS_MPI STREQUAL "AUTO")
  message(FATAL_ERROR "QLOSS_MPI must be AUTO, ON or OFF, got '${QLOSS_MPI}'")
endif()
message(STATUS "qloss-mpi (QLOSS_MPI=${QLOSS_MPI}): ${QLOSS_BUILD_MPI}")

# A clean build's time (docs/performance.md, "Build time"). QLOSS_UNITY compiles each library's
# files in batches of 8, one translation unit per batch (CMake's unity build), so Eigen's templates
# are instantiated and optimised once per batch instead of once per file; QLOSS_PCH (below) parses
# the common headers once. A static library's files compile without waiting for the libraries it
# links (CMAKE_OPTIMIZE_DEPENDENCIES), so both cores stay busy. None of it changes the code the
# compiler is given (-ffp-contract=off: inlining across files changes no rounding); the tests check
# the bits as in any build. A unity batch is one scope: two files of a library must not define the
# same name in their anonymous namespaces (the build then fails, or an overload of the other file's
# could be chosen; CONTRIBUTING.md). -DQLOSS_UNITY=OFF compiles file by file (a faster rebuild of
# one changed file).
option(QLOSS_UNITY "Compile each library in batches of files (a faster clean build)" ON)
set(CMAKE_UNITY_BUILD ${QLOSS_UNITY})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
set(CMAKE_OPTIMIZE_DEPENDENCIES ON)

# Everything includes from the repository root: #include "core/tensor.h".
include_directories(${CMAKE_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(nn)
add_subdirectory(geometry)
add_subdirectory(losses)
add_subdirectory(tools)

# Precompiled headers (QLOSS_PCH): Eigen and the standard headers most files include are parsed
# once, for qloss_core_base, and every other library and binary of core/ ... tools/ reuses that
# parse (the tests reuse qloss_test_main's, which adds doctest). Parsing them was about half of a
# clean build's compiler time (docs/performance.md, "Build time"). Nothing else changes: the
# compiler reads the same headers first, with the same flags. qloss_io, which does not see Eigen,
# keeps its own includes.
option(QLOSS_PCH "Precompile Eigen and the common standard headers once (a faster build)" ON)
set(QLOSS_PCH_HEADERS <Eigen/Core> <Eigen/Geometry> <algorithm> <array> <chrono> <cmath> <cstdint>
    <cstdio> <cstring> <filesystem> <fstream> <functional> <limits> <map> <memory> <optional>
    <set> <sstream> <string> <string_view> <utility> <vector>)
# qloss_reuse_pch(OWNER DIR): every library and binary defined in DIR and below reuses OWNER's.
function(qloss_reuse_pch owner dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(NOT t STREQUAL owner AND NOT t STREQUAL "qloss_io" AND type MATCHES "STATIC_LIBRARY|EXECUTABLE")
      target_precompile_headers(${t} REUSE_FROM ${owner})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    qloss_reuse_pch(${owner} ${d})
  endforeach()
endfunction()
if(QLOSS_PCH)
  target_precompile_headers(qloss_core_base PRIVATE ${QLOSS_PCH_HEADERS})
  foreach(dir core nn geometry losses tools)
    qloss_reuse_pch(qloss_core_base ${CMAKE_SOURCE_DIR}/${dir})
  endforeach()
endif()

if(QLOSS_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
