# An outside project that uses an installed piezoflag, as a new user would: C++ only.
# Built and run twice by tests/install_consumer/run.sh (ctest entry install_consumer):
#  - CONSUMER_WHOLE_PACKAGE=OFF: find_package(piezoflag COMPONENTS structure) and
#    piezoflag::structure only. The configure step fails if the component loaded more
#    than structure and types, or found a package that only other components need.
#  - CONSUMER_WHOLE_PACKAGE=ON: find_package(piezoflag) with every component, and
#    piezoflag::structure, ::provenance and ::core (the HDF5, MPI, toml++, FFTW3,
#    LAPACK, OpenMP and CHOLMOD link lines) in a project that never enabled C.
cmake_minimum_required(VERSION 3.20)
project(piezoflag_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
option(CONSUMER_WHOLE_PACKAGE "find_package(piezoflag) with every component" OFF)

set(components types structure fluid provenance analysis model coupling config io core program)

if(NOT CONSUMER_WHOLE_PACKAGE)
  # A component that does not exist: not found (and says so), and nothing loaded.
  find_package(piezoflag 0.1 QUIET COMPONENTS no_such_component)
  if(piezoflag_FOUND OR NOT piezoflag_NOT_FOUND_MESSAGE MATCHES "no_such_component")
    message(FATAL_ERROR "COMPONENTS no_such_component: piezoflag_FOUND '${piezoflag_FOUND}', "
      "message '${piezoflag_NOT_FOUND_MESSAGE}'")
  endif()

  find_package(piezoflag 0.1 REQUIRED COMPONENTS structure
    OPTIONAL_COMPONENTS no_such_component)

  # structure and the types it links, nothing else.
  foreach(comp IN LISTS components)
    if(comp STREQUAL "program")
      set(target piezoflag::piezoflag)
    else()
      set(target piezoflag::${comp})
    endif()
    if(comp STREQUAL "structure" OR comp STREQUAL "types")
      if(NOT TARGET ${target} OR NOT piezoflag_${comp}_FOUND)
        message(FATAL_ERROR "COMPONENTS structure did not load ${target}")
      endif()
    elseif(TARGET ${target} OR DEFINED piezoflag_${comp}_FOUND)
      message(FATAL_ERROR "COMPONENTS structure also loaded the component ${comp}")
    endif()
  endforeach()
  if(piezoflag_no_such_component_FOUND)
    message(FATAL_ERROR "an optional component that does not exist reads as found")
  endif()
  # The packages that only other components need were not looked for (structure needs
  # SUNDIALS, Eigen3 and fmt; SUNDIALS's own config looks for OpenMP), and C stays off.
  foreach(pkg HDF5 MPI tomlplusplus LAPACK nlohmann_json PkgConfig FFTW3)
    if(DEFINED ${pkg}_FOUND)
      message(FATAL_ERROR "COMPONENTS structure looked for ${pkg} (${pkg}_FOUND is "
        "'${${pkg}_FOUND}'), which only other components need")
    endif()
  endforeach()
  if(CMAKE_C_COMPILER_LOADED)
    message(FATAL_ERROR "COMPONENTS structure enabled the C language")
  endif()
  foreach(pkg SUNDIALS Eigen3 fmt)
    if(NOT ${pkg}_FOUND)
      message(FATAL_ERROR "COMPONENTS structure did not find ${pkg}")
    endif()
  endforeach()

  add_executable(consumer main.cpp)
  target_link_libraries(consumer PRIVATE piezoflag::structure)
else()
  find_package(piezoflag 0.1 REQUIRED)

  foreach(comp IN LISTS components)
    if(comp STREQUAL "program")
      set(target piezoflag::piezoflag)
    else()
      set(target piezoflag::${comp})
    endif()
    if(NOT TARGET ${target} OR NOT piezoflag_${comp}_FOUND)
      message(FATAL_ERROR "find_package(piezoflag) did not load ${target}")
    endif()
  endforeach()

  add_executable(consumer main.cpp)
  target_link_libraries(consumer PRIVATE piezoflag::structure piezoflag::provenance
    piezoflag::core)
  target_compile_definitions(consumer PRIVATE CONSUMER_PROVENANCE)
endif()
