# One doctest executable built from every tests/test_*.cpp. Its ctest entries are not
# listed here: each TEST_SUITE carries its label in the source (tests/test_helpers.hpp),
# and tests/add_suites.cmake, run by ctest, asks the built binary for its suites
# (`piezoflag_tests --list-labelled-suites`) and adds one entry per suite,
# `piezoflag_tests --test-suite=SUITE`, with that label: unit, validation (both in CI) or
# slow (left out of CI: `ctest -L slow`). A filter that selects no test case fails.
file(GLOB PIEZOFLAG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(piezoflag_tests ${PIEZOFLAG_TEST_SOURCES})
target_link_libraries(piezoflag_tests PRIVATE piezoflag_commands piezoflag_core piezoflag_validation piezoflag_bench
  doctest::doctest Eigen3::Eigen OpenMP::OpenMP_CXX)
# The fluid's unit tests reach its internals (grid, operators, solvers) directly.
target_include_directories(piezoflag_tests PRIVATE ${PROJECT_SOURCE_DIR}/fluid
  ${CHOLMOD_INCLUDE_DIR})
target_compile_definitions(piezoflag_tests PRIVATE
  PIEZOFLAG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
  PIEZOFLAG_TEST_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenes"
  PIEZOFLAG_EXECUTABLE="$<TARGET_FILE:piezoflag>")
# The `examples` suite runs the command-line program.
add_dependencies(piezoflag_tests piezoflag)

# ctest includes this file each time it reads the tests (ctest -N too), so the entries
# always match the binary that was built.
set(PIEZOFLAG_SUITES_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/piezoflag_tests_suites.cmake)
file(GENERATE OUTPUT ${PIEZOFLAG_SUITES_INCLUDE} CONTENT
"set(PIEZOFLAG_TEST_EXECUTABLE [==[$<TARGET_FILE:piezoflag_tests>]==])
set(PIEZOFLAG_TEST_WORKING_DIRECTORY [==[${CMAKE_CURRENT_BINARY_DIR}]==])
include([==[${CMAKE_CURRENT_SOURCE_DIR}/add_suites.cmake]==])
")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${PIEZOFLAG_SUITES_INCLUDE})

# Scripts that drive the command-line program (not doctest suites).
add_test(NAME cli_bad_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_bad_input PROPERTIES LABELS unit)

add_test(NAME cli_run_dirs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_dirs.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_run_dirs PROPERTIES LABELS unit)

add_test(NAME cli_faults
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/faults.sh $<TARGET_FILE:piezoflag>)
set_tests_properties(cli_faults PROPERTIES LABELS unit)

# Run directories and inputs received from elsewhere: links, FIFOs, devices, shared sweep
# outs, grids beyond the memory, studies that cannot be made (~10 s).
add_test(NAME cli_received_dirs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/received_dirs.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_received_dirs PROPERTIES LABELS unit)

add_test(NAME cli_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_sweep PROPERTIES LABELS unit)

# Cluster sweeps: --case, --shard, --collect, case locks, mpirun -n 2, restart of a killed
# case, with the examples/slurm scripts run as a job would run them (~15 s).
add_test(NAME cli_cluster_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cluster_sweep.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples ${PROJECT_SOURCE_DIR}/examples/slurm)
set_tests_properties(cli_cluster_sweep PROPERTIES LABELS unit)

# Runs that stop when settled: run.until's checks, a capped coupled sweep, the cap raised.
add_test(NAME cli_settle_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/settle_sweep.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples ${CMAKE_CURRENT_SOURCE_DIR}/scenes/tiny_flag.toml)
set_tests_properties(cli_settle_sweep PROPERTIES LABELS unit
  ENVIRONMENT "PIEZOFLAG_PYTHONPATH=${PROJECT_SOURCE_DIR}/python")

add_test(NAME cli_plot_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/plot_sweep.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples ${PROJECT_SOURCE_DIR}/scripts/plot_sweep.py)
set_tests_properties(cli_plot_sweep PROPERTIES LABELS unit SKIP_RETURN_CODE 77)

# The Python package (python/piezoflag) against runs of the built program: Debian's
# interpreter (it sees python3-numpy/-pandas/-h5py), the repository's python/ on the path
# (so the test needs no set-up step), about 5 s. Exit 77 (skip) without those packages.
add_test(NAME python_package
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/run_tests.py)
set_tests_properties(python_package PROPERTIES LABELS unit SKIP_RETURN_CODE 77
  ENVIRONMENT "PIEZOFLAG_EXE=$<TARGET_FILE:piezoflag>;PYTHONPATH=${PROJECT_SOURCE_DIR}/python;OMP_NUM_THREADS=1")

# The measured numbers the docs quote (docs/*.md, README.md, examples/*.toml comments) against
# the committed data they are generated from (docs/data): scripts/docs_numbers.py --check fails
# naming each generated block that differs; `python3 scripts/docs_numbers.py` rewrites them.
# The self-test checks the checker on a temporary doc with a wrong number. Stdlib only, < 1 s.
add_test(NAME docs_numbers
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/docs_numbers.py --check)
set_tests_properties(docs_numbers PROPERTIES LABELS unit)
add_test(NAME docs_numbers_self_test
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/docs_numbers.py --self-test)
set_tests_properties(docs_numbers_self_test PROPERTIES LABELS unit)

# An outside CMake project against an install of this build (docs/user-guide.md "Building and
# installing").
add_test(NAME install_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CXX_COMPILER})
# It builds and runs a program: validation, not unit.
set_tests_properties(install_consumer PROPERTIES LABELS validation TIMEOUT 300)
