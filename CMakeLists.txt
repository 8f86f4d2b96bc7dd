cmake_minimum_required(VERSION 3.25)
project(stewart_calib VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------
# Options
# ---------------------------------------------------------------------------
option(STEWART_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(STEWART_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(STEWART_BUILD_TESTS "Build the Catch2 test suite" ON)
option(STEWART_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(STEWART_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang; scripts/fuzz)" OFF)
option(STEWART_BUILD_TOOLS "Build the stewart command line (tools/); off in the lean sanitizer build" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(cmake/StewartWarnings.cmake)

# GCC links with gold (binutils, already here): the ~60 test and tool executables link about twice as fast as
# with ld.bfd (measured 1.22 -> 0.58 s for one test executable). Not with clang: gold warns on every ASan
# binary of clang 14 ("Cannot export local symbol '__asan_check_load_add_16_R8'").
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=gold" STEWART_HAVE_GOLD)
  if(STEWART_HAVE_GOLD)
    add_link_options(-fuse-ld=gold)
  endif()
endif()

# ---------------------------------------------------------------------------
# Dependencies (Debian packages; see scripts/deps/apt.txt)
# ---------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# ---------------------------------------------------------------------------
# Project
# ---------------------------------------------------------------------------
# Folders in dependency order (DESIGN.md): kinematics <- vision <- daemon, sim, tools;
# lcmtypes <- daemon, sim; kinematics, lcmtypes <- kit. A folder joins the build once it has a CMakeLists.txt.
set(STEWART_VENV "${PROJECT_SOURCE_DIR}/.venv" CACHE PATH "Project Python venv (scripts/setup)")
foreach(dir kinematics common vision lcmtypes kit daemon sim tools)
  if(dir STREQUAL tools AND NOT STEWART_BUILD_TOOLS)
    continue()
  endif()
  if(EXISTS ${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(STEWART_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2.13 REQUIRED)
  include(Catch)
  add_subdirectory(tests)
endif()

if(STEWART_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(STEWART_FUZZ)
  add_subdirectory(fuzz)
endif()

# Install rules, the exported CMake package, pkg-config and the Debian packages (cpack): cmake/install.cmake.
include(cmake/install.cmake)
