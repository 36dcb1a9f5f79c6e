# The components of the installed package (cmake/piezoflagConfig.cmake.in), derived from
# what each library links, so that the package config cannot drift from CMakeLists.txt.
#
# piezoflag_component_table(<out-var> <component>...)
#
# The components are the libraries piezoflag_<component>, in dependency order (each after
# the components it links; out of order is a configure error). For each one it reads the
# target's LINK_LIBRARIES and INTERFACE_LINK_LIBRARIES (the libraries are static, so a
# PRIVATE link is part of what a consumer links too, as $<LINK_ONLY:...>) and writes into
# <out-var> the CMake code
#   set(_piezoflag_<component>_components <the piezoflag components it links>)
#   set(_piezoflag_<component>_packages <the packages of the imported targets it links>)
# which the package config reads. An imported target is named for its package by its
# namespace (PIEZOFLAG_PACKAGE_OF_<namespace> below); one of a namespace not listed there
# is a configure error, so a new dependency has to be added here and to
# _piezoflag_find_package in the package config, which knows how each package is found.
# Libraries linked by absolute path (CHOLMOD) need nothing found.

set(PIEZOFLAG_PACKAGE_OF_SUNDIALS SUNDIALS)
set(PIEZOFLAG_PACKAGE_OF_Eigen3 Eigen3)
set(PIEZOFLAG_PACKAGE_OF_fmt fmt)
set(PIEZOFLAG_PACKAGE_OF_nlohmann_json nlohmann_json)
set(PIEZOFLAG_PACKAGE_OF_tomlplusplus tomlplusplus)
set(PIEZOFLAG_PACKAGE_OF_hdf5 HDF5)
set(PIEZOFLAG_PACKAGE_OF_LAPACK LAPACK)
set(PIEZOFLAG_PACKAGE_OF_OpenMP OpenMP)
set(PIEZOFLAG_PACKAGE_OF_MPI MPI)
# PkgConfig::<X> is a module found with pkg_check_modules: its own entry, by target name.
set(PIEZOFLAG_PACKAGE_OF_PkgConfig_FFTW3 FFTW3)

function(piezoflag_component_table out_var)
  set(table "")
  set(done "")
  foreach(comp IN LISTS ARGN)
    set(comps "")
    set(packages "")
    get_target_property(links piezoflag_${comp} LINK_LIBRARIES)
    get_target_property(interface_links piezoflag_${comp} INTERFACE_LINK_LIBRARIES)
    foreach(item IN LISTS links interface_links)
      if(item MATCHES "-NOTFOUND$" OR item STREQUAL "")
        continue()
      endif()
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" item "${item}")
      if(item MATCHES "^piezoflag(_|::)(.+)$")
        set(dep ${CMAKE_MATCH_2})
        if(NOT dep IN_LIST done)
          message(FATAL_ERROR "piezoflag_${comp} links piezoflag_${dep}, which is not a "
            "component listed before it (PIEZOFLAG_EXPORTED in CMakeLists.txt)")
        endif()
        list(APPEND comps ${dep})
        continue()
      endif()
      # (${CMAKE_MATCH_1} in an if() is expanded before the match: one match per if.)
      set(package "")
      if(item MATCHES "^PkgConfig::(.+)$")
        set(package "${PIEZOFLAG_PACKAGE_OF_PkgConfig_${CMAKE_MATCH_1}}")
      elseif(item MATCHES "^([A-Za-z0-9_]+)::")
        set(package "${PIEZOFLAG_PACKAGE_OF_${CMAKE_MATCH_1}}")
      elseif(IS_ABSOLUTE "${item}" AND NOT item MATCHES "[<>]")
        # A library file by path: the consumer links the same file.
        continue()
      endif()
      if(package STREQUAL "")
        message(FATAL_ERROR "piezoflag_${comp} links '${item}': the installed package does "
          "not know which package provides it (cmake/package_components.cmake)")
      endif()
      list(APPEND packages ${package})
    endforeach()
    list(REMOVE_DUPLICATES comps)
    list(REMOVE_DUPLICATES packages)
    string(APPEND table "set(_piezoflag_${comp}_components ${comps})\n"
      "set(_piezoflag_${comp}_packages ${packages})\n")
    list(APPEND done ${comp})
  endforeach()
  set(${out_var} "${table}" PARENT_SCOPE)
endfunction()
