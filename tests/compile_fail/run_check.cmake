# SPDX-License-Identifier: MIT
# One compile check (tests/compile_fail/compile_checks.cmake registers them):
#   cmake -DCXX=compiler -DKIND=gcc|clang -DSRC=file.cpp -DINCLUDES="dir|dir|..." -DMODE=fail|ok -P run_check.cmake
# MODE=ok: the file must compile (-fsyntax-only). MODE=fail: it must NOT compile, and the
# compiler's output must contain every "// expect: TEXT" line of the file and every
# "// expect-<KIND>: TEXT" line (the text verbatim; LC_ALL=C keeps the quotes ASCII).
string(REPLACE "|" ";" _dirs "${INCLUDES}")
set(_args -std=c++17 -fsyntax-only)
foreach(d IN LISTS _dirs)
  if(d AND NOT d STREQUAL "/usr/include")  # a system directory: already searched, and last
    list(APPEND _args "-I${d}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E env LC_ALL=C ${CXX} ${_args} ${SRC}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(MODE STREQUAL "ok")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${SRC} must compile with ${KIND} but does not:\n${out}")
  endif()
  return()
endif()
if(rc EQUAL 0)
  message(FATAL_ERROR "${SRC} must NOT compile with ${KIND}, but it does")
endif()
file(STRINGS ${SRC} _lines REGEX "^// expect(-${KIND})?: ")
if(NOT _lines)
  message(FATAL_ERROR "${SRC}: no '// expect: ' line for ${KIND}: nothing to check")
endif()
foreach(l IN LISTS _lines)
  string(REGEX REPLACE "^// expect(-${KIND})?: " "" _want "${l}")
  string(FIND "${out}" "${_want}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "${SRC} fails with ${KIND} as it should, but its output lacks\n  ${_want}\noutput:\n${out}")
  endif()
endforeach()
message(STATUS "${SRC}: refused by ${KIND} with the expected message")
