# One doctest executable; each ctest entry runs one test suite and carries a
# label: unit, validation (in CI) or slow (left out of CI: `ctest -L slow`).
add_executable(piezoflag_tests
  test_main.cpp
  test_config.cpp
  test_analytic.cpp
  test_time_series.cpp
  test_output.cpp
  test_beam.cpp
  test_validation.cpp
  test_ghia.cpp
  test_fluid.cpp
  test_fluid_validation.cpp
  test_fsi.cpp
  test_spectrum.cpp
  test_dmd.cpp
  test_run_analysis.cpp
  test_design.cpp
  test_sweep.cpp
  test_atomic_file.cpp
  test_flag_summary.cpp)
target_link_libraries(piezoflag_tests PRIVATE piezoflag_core doctest::doctest)
target_compile_definitions(piezoflag_tests PRIVATE
  PIEZOFLAG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

function(piezoflag_suite suite label)
  add_test(NAME ${suite} COMMAND piezoflag_tests --test-suite=${suite} --duration=true)
  set_tests_properties(${suite} PROPERTIES LABELS ${label})
endfunction()

piezoflag_suite(config unit)
piezoflag_suite(analytic unit)
piezoflag_suite(time_series unit)
piezoflag_suite(output unit)
piezoflag_suite(beam unit)
piezoflag_suite(fluid_unit unit)
piezoflag_suite(ghia unit)
piezoflag_suite(pinned_pinned validation)
piezoflag_suite(forced_heave validation)
piezoflag_suite(energy validation)
piezoflag_suite(convergence validation)
piezoflag_suite(large_deflection validation)
piezoflag_suite(hard_cases validation)
piezoflag_suite(fluid_taylor_green validation)
piezoflag_suite(fluid_channel validation)
piezoflag_suite(fluid_cavity validation)
piezoflag_suite(fluid_freestream validation)
piezoflag_suite(fsi_unit unit)
piezoflag_suite(fsi_cylinder validation)
piezoflag_suite(fsi_flag validation)
piezoflag_suite(fsi_restart validation)
piezoflag_suite(spectrum unit)
piezoflag_suite(dmd unit)
piezoflag_suite(run_analysis validation)
piezoflag_suite(design unit)
piezoflag_suite(sweep_unit unit)
piezoflag_suite(slow slow)

add_test(NAME cli_bad_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_bad_input PROPERTIES LABELS unit)

add_test(NAME cli_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_sweep PROPERTIES LABELS unit)

add_test(NAME cli_plot_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/plot_sweep.sh $<TARGET_FILE:piezoflag>
          ${PROJECT_SOURCE_DIR}/examples ${PROJECT_SOURCE_DIR}/scripts/plot_sweep.py)
set_tests_properties(cli_plot_sweep PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
