# Vicinity server: one library per stage of the data's path (see docs/ARCHITECTURE.md).
# Layering is expressed only through target_link_libraries:
#   base -> math -> scene -> (trace, textures) -> (bake, render, edges) -> distributed (optional) -> codec -> jobs -> catalog -> (live, api) -> session -> net -> app
cmake_minimum_required(VERSION 3.25)
project(vicinity LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VICINITY_TESTS "Build the unit tests" ON)
option(VICINITY_BENCH "Build the benchmarks" ON)
set(VICINITY_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

# Warnings and flags every target of ours uses (pbrt-v4 style: one INTERFACE target).
add_library(vicinity_flags INTERFACE)
target_compile_options(vicinity_flags INTERFACE
  -Wall -Wextra -Wpedantic -Werror -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wcast-align -Wnull-dereference -Wimplicit-fallthrough
  # GCC 12 reports false -Wrestrict positives inside std::string at -O3 (GCC bug 105329).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  # Nothing reads errno after a math call; without this GCC cannot vectorise loops with sqrt.
  -fno-math-errno)
if(VICINITY_SANITIZE)
  target_compile_options(vicinity_flags INTERFACE -fsanitize=${VICINITY_SANITIZE} -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=all)
  target_link_options(vicinity_flags INTERFACE -fsanitize=${VICINITY_SANITIZE})
endif()

# Third-party packages used by several modules, found once so every directory sees their targets.
find_package(TBB REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(OpenEXR 3 REQUIRED CONFIG)

# MPI-distributed bakes (`vicinity bake --mpi`, src/distributed/): VICINITY_MPI is AUTO by
# default, which is ON whenever an MPI C library is found (Debian: libopenmpi-dev) and is looked
# for again at every configure, so installing MPI later turns it on; OFF builds without it (and
# `--mpi` then says so), ON requires it. Everything else builds and tests without MPI.
set(VICINITY_MPI AUTO CACHE STRING "MPI-distributed bakes: AUTO (on when MPI is found), ON or OFF")
set_property(CACHE VICINITY_MPI PROPERTY STRINGS AUTO ON OFF)
if(NOT VICINITY_MPI STREQUAL "OFF")
  enable_language(C)  # FindMPI's C component needs the C compiler
  find_package(MPI COMPONENTS C QUIET)
  if(VICINITY_MPI STREQUAL "ON" AND NOT MPI_C_FOUND)
    message(FATAL_ERROR "VICINITY_MPI is ON but no MPI C library was found (Debian: apt-get install libopenmpi-dev)")
  endif()
endif()
if(MPI_C_FOUND AND NOT VICINITY_MPI STREQUAL "OFF")
  set(VICINITY_WITH_MPI ON)
else()
  set(VICINITY_WITH_MPI OFF)
endif()
message(STATUS "vicinity: MPI-distributed bakes ${VICINITY_WITH_MPI} (VICINITY_MPI=${VICINITY_MPI})")

if(VICINITY_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

include(cmake/PrecompiledHeaders.cmake)
vicinity_pch_donors()

# vicinity_add_test(NAME SOURCES... LIBS ...): a GoogleTest executable registered with ctest.
function(vicinity_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main vicinity_flags)
  # A test's own sources (GoogleTest's macros, the expected values) at -O2 in Release: the code
  # under test is the modules' libraries, built at Release's -O3 as the binary uses them (only
  # header code a test calls is compiled at -O2 there); -O3 cost the test sources up to a third
  # more compile time (docs/BENCHMARKS.md, "make test time").
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O2>)
  target_compile_definitions(${name} PRIVATE
    VICINITY_TESTDATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/testdata"
    VICINITY_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../../shared/data")
  vicinity_use_pch(${name} TEST)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(src/base)
add_subdirectory(src/math)
add_subdirectory(src/scene)
add_subdirectory(src/trace)
add_subdirectory(src/textures)
add_subdirectory(src/edges)
add_subdirectory(src/codec)
add_subdirectory(src/render)
add_subdirectory(src/bake)
if(VICINITY_WITH_MPI)
  add_subdirectory(src/distributed)
endif()
add_subdirectory(src/jobs)
add_subdirectory(src/catalog)
add_subdirectory(src/live)
add_subdirectory(src/api)
add_subdirectory(src/imageio)
add_subdirectory(src/proto)
add_subdirectory(src/session)
add_subdirectory(src/net)
add_subdirectory(src/app)
if(VICINITY_BENCH)
  add_subdirectory(bench EXCLUDE_FROM_ALL)
endif()

# Every module of ours reuses the libraries' precompiled headers (cmake/PrecompiledHeaders.cmake);
# the bake builds its own under its floating-point options. vicinity_proto is generated code
# built with its own flags.
set(VICINITY_PCH_USERS vicinity_base vicinity_scene vicinity_trace vicinity_textures vicinity_edges vicinity_codec
    vicinity_render vicinity_jobs vicinity_catalog vicinity_live vicinity_api vicinity_imageio vicinity_session
    vicinity_net vicinity)
if(VICINITY_WITH_MPI)
  list(APPEND VICINITY_PCH_USERS vicinity_distributed)
endif()
foreach(target IN LISTS VICINITY_PCH_USERS)
  vicinity_use_pch(${target} LIBRARY)
endforeach()
vicinity_use_pch(vicinity_bake OWN)
