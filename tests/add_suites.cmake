# Run by ctest (through the TEST_INCLUDE_FILES of tests/CMakeLists.txt) each time it reads
# the tests: one ctest entry per doctest suite of the built binary, named after the suite,
# labelled as its TEST_SUITE says (tests/test_helpers.hpp). Input:
#   PIEZOFLAG_TEST_EXECUTABLE         the built piezoflag_tests
#   PIEZOFLAG_TEST_WORKING_DIRECTORY  where the entries run
# When the binary is missing or cannot list its suites, a single failing entry stands in
# for them under every label, so that no `ctest -L ...` passes by running nothing.

set(_exe "${PIEZOFLAG_TEST_EXECUTABLE}")
set(_all_labels "unit;validation;slow")

if(NOT EXISTS "${_exe}")
  add_test(piezoflag_tests_NOT_BUILT "${_exe}")
  set_tests_properties(piezoflag_tests_NOT_BUILT PROPERTIES LABELS "${_all_labels}")
  return()
endif()

execute_process(
  COMMAND "${_exe}" --list-labelled-suites
  WORKING_DIRECTORY "${PIEZOFLAG_TEST_WORKING_DIRECTORY}"
  OUTPUT_VARIABLE _out
  ERROR_VARIABLE _err
  RESULT_VARIABLE _rc
  TIMEOUT 60)

set(_bad "")
if(NOT _rc EQUAL 0)
  set(_bad "exit ${_rc}: ${_err}")
else()
  string(REPLACE "\n" ";" _lines "${_out}")
  set(_entries "")
  foreach(_line IN LISTS _lines)
    if(_line STREQUAL "")
      continue()
    elseif(_line MATCHES "^([A-Za-z0-9_]+) (unit|validation|slow)$")
      list(APPEND _entries "${CMAKE_MATCH_1}" "${CMAKE_MATCH_2}")
    else()
      set(_bad "unexpected line '${_line}'")
      break()
    endif()
  endforeach()
  if(_bad STREQUAL "" AND _entries STREQUAL "")
    set(_bad "no suites listed")
  endif()
endif()

if(NOT _bad STREQUAL "")
  # A failing stand-in that prints the reason: no `ctest -L ...` passes by running nothing.
  set(_why "piezoflag_tests --list-labelled-suites failed: ${_bad}")
  message(WARNING "${_why}")
  add_test(suite_discovery /bin/sh -c "printf '%s\\n' \"$1\" >&2; exit 1" sh "${_why}")
  set_tests_properties(suite_discovery PROPERTIES LABELS "${_all_labels}")
  return()
endif()

while(_entries)
  list(POP_FRONT _entries _suite _label)
  add_test(${_suite} "${_exe}" --test-suite=${_suite} --duration=true)
  set_tests_properties(${_suite} PROPERTIES
    LABELS ${_label} WORKING_DIRECTORY "${PIEZOFLAG_TEST_WORKING_DIRECTORY}")
endwhile()
