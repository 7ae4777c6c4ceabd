cmake_minimum_required(VERSION 3.22)
project(mgtcal VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MGTCAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MGTCAL_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(MGTCAL_BUILD_PYTHON "Build the Python module (python/) when pybind11 is found" ON)
option(MGTCAL_FUZZ "Also build the libFuzzer harnesses (clang; scripts/fuzz.sh)" OFF)
option(MGTCAL_WITH_MPI "Let mpirun spread a run over processes (mpi/) when an MPI is found" ON)
option(MGTCAL_MIMALLOC "Link the programs with mimalloc (Debian's libmimalloc-dev) in place of glibc's malloc, when found; OFF in the sanitizer builds, whose runtimes replace malloc themselves" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
# A trial allocates and frees thousands of small blocks (dynamic-size Eigen matrices, strings):
# with mimalloc a trial of scenarios/paper.yaml takes 7 % fewer instructions than with glibc's
# malloc, with byte-identical outputs (README.md, "Speed"). Linked, its shared library replaces
# malloc and free for the whole process.
if(MGTCAL_MIMALLOC)
  find_package(mimalloc 2.0 QUIET)
  if(NOT mimalloc_FOUND)
    message(STATUS "mimalloc not found (libmimalloc-dev, scripts/setup.sh): the programs use glibc's malloc")
  endif()
endif()
# The programs only (mgtcal, the benchmarks and the tests): the Python module lives in an
# interpreter that has allocated with glibc's malloc before it loads the module.
function(mgtcal_link_allocator target)
  if(MGTCAL_MIMALLOC AND mimalloc_FOUND)
    target_link_libraries(${target} PRIVATE mimalloc)
  endif()
endfunction()
# Debian's libopenmpi-dev (scripts/setup.sh). Without it mgtcal builds without mpirun support.
# The C interface from C++ (MPI_CXX_SKIP_MPICXX: without Open MPI's deprecated C++ bindings).
if(MGTCAL_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
endif()

# The Python module (python/) is built with the system's interpreter (a pyenv shim may come
# first on PATH) when Debian's pybind11-dev is installed. Its shared library links the static
# libraries below, so they are compiled position-independent.
if(MGTCAL_BUILD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(pybind11_FOUND)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_library(mgtcal_warnings INTERFACE)
target_compile_options(mgtcal_warnings INTERFACE -Wall -Wextra -Wpedantic)

# Every library includes headers as "core/...", "sim/...", "estimators/...", "experiment/...".
set(MGTCAL_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
# The WMM2025 coefficients ship with the source; sim converts them at load time.
set(MGTCAL_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/sim/data)

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(estimators)
add_subdirectory(experiment)
add_subdirectory(app)
if(MPI_CXX_FOUND)
  add_subdirectory(mpi)
endif()
if(pybind11_FOUND)
  add_subdirectory(python)
endif()

if(MGTCAL_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MGTCAL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
