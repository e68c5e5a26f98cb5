cmake_minimum_required(VERSION 3.20)
project(rodflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Optimised but reproducible: -O3, no -ffast-math, no FMA contraction so that
# results do not depend on which instructions the compiler happens to fuse.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)

option(RODFLOW_BUILD_TESTS "Build the tests" ON)
option(RODFLOW_BUILD_BENCHMARKS "Build the benchmarks" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

execute_process(COMMAND git rev-parse --short HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE RODFLOW_GIT_HASH
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RODFLOW_GIT_HASH)
  set(RODFLOW_GIT_HASH "unknown")
else()
  # The hash is results' provenance: configure again (and rebuild what
  # includes version.hpp) whenever HEAD moves, not only at the first cmake.
  execute_process(COMMAND git rev-parse --git-path HEAD
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE _rodflow_head
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND git symbolic-ref -q HEAD
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE _rodflow_ref
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  set(_rodflow_watch ${_rodflow_head})
  if(_rodflow_ref)
    execute_process(COMMAND git rev-parse --git-path ${_rodflow_ref}
      WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE _rodflow_ref_file
      OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    list(APPEND _rodflow_watch ${_rodflow_ref_file})
  endif()
  execute_process(COMMAND git rev-parse --git-path packed-refs
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE _rodflow_packed
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  list(APPEND _rodflow_watch ${_rodflow_packed})
  foreach(_f IN LISTS _rodflow_watch)
    if(NOT IS_ABSOLUTE "${_f}")
      set(_f "${CMAKE_SOURCE_DIR}/${_f}")
    endif()
    if(EXISTS "${_f}")
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_f}")
    endif()
  endforeach()
endif()

add_subdirectory(engine)
add_subdirectory(db)
add_subdirectory(jobrunner)

if(RODFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(RODFLOW_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
