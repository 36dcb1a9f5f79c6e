# Run at build time (cmake -P) by the target piezoflag_git_describe: writes OUT, a C++
# source that defines piezoflag::build_git_describe() and build_git_hash(), from
# `git describe --always --dirty` and `git rev-parse HEAD` in SOURCE_DIR. OUT is rewritten
# only when its text changes, so a build after a commit or an edit recompiles one file and
# an unchanged tree recompiles nothing. Outside a git checkout both say "unknown".
set(describe "unknown")
set(hash "unknown")
find_program(GIT_EXECUTABLE git)
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} describe --always --dirty
                  OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND out)
    set(describe "${out}")
  endif()
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} rev-parse HEAD
                  OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND out)
    set(hash "${out}")
    if(describe MATCHES "-dirty$")
      string(APPEND hash "-dirty")
    endif()
  endif()
endif()
set(text "// Generated at build time by cmake/git_describe.cmake. Do not edit.
#include <string_view>

namespace piezoflag {
std::string_view build_git_describe() { return \"${describe}\"; }
std::string_view build_git_hash() { return \"${hash}\"; }
} // namespace piezoflag
")
set(old "")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
