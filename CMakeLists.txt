cmake_minimum_required(VERSION 3.20)
project(piezoflag VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every dependency is a Debian 12 package (see README "Set-up").
find_package(SUNDIALS 6.4 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(doctest REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)

# --- structure: the beam–circuit system (knows nothing of the fluid) -------
add_library(piezoflag_structure
  structure/beam.cpp
  structure/initial_shape.cpp
  structure/sparse_pattern.cpp
  structure/sundials_raii.cpp
  structure/ida_integrator.cpp
  structure/fixed_step_integrator.cpp
  structure/integrator_factory.cpp)
target_include_directories(piezoflag_structure PUBLIC include structure)
target_link_libraries(piezoflag_structure PUBLIC
  Eigen3::Eigen fmt::fmt
  SUNDIALS::idas_shared SUNDIALS::sunlinsolklu_shared
  SUNDIALS::sunmatrixsparse_shared SUNDIALS::nvecserial_shared)

# --- fluid: fluid models behind FluidModel (knows nothing of piezoelectricity)
add_library(piezoflag_fluid fluid/none.cpp fluid/fluid_factory.cpp)
target_include_directories(piezoflag_fluid PUBLIC include fluid)
target_link_libraries(piezoflag_fluid PUBLIC fmt::fmt)

# --- src: configuration, driver, output, analysis, validation references --
add_library(piezoflag_core
  src/config.cpp
  src/run_driver.cpp
  src/output/timeseries_csv.cpp
  src/output/summary_json.cpp
  src/output/fields_h5.cpp
  src/analysis/time_series.cpp
  src/validation/analytic.cpp
  src/validation/cases.cpp
  src/bench/bench_structure.cpp)
target_include_directories(piezoflag_core PUBLIC include src)
target_link_libraries(piezoflag_core PUBLIC
  piezoflag_structure piezoflag_fluid
  tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json fmt::fmt
  hdf5::hdf5_cpp hdf5::hdf5)
target_compile_definitions(piezoflag_core PRIVATE
  PIEZOFLAG_SCRIPTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scripts")

add_executable(piezoflag src/main.cpp)
target_link_libraries(piezoflag PRIVATE piezoflag_core CLI11::CLI11)

enable_testing()
add_subdirectory(tests)
