# An outside project that uses an installed piezoflag: find_package + piezoflag::structure.
# Built and run by tests/install_consumer/run.sh (ctest entry install_consumer).
cmake_minimum_required(VERSION 3.20)
project(piezoflag_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(piezoflag 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE piezoflag::structure piezoflag::provenance)
