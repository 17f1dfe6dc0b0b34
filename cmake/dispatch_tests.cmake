# SPDX-License-Identifier: MIT
# Tests of the run-time ISA dispatch (include/s3gaze/net/simd/dispatch.hpp), included from
# tests/CMakeLists.txt; only when the project's programs use s3gaze::dispatch (S3GAZE_DEV_DISPATCH).
#  - "dispatch: symbols": no weak (linker-chosen) symbol of a per-ISA object lies outside its
#    own namespace s3gaze_isa_<name>, so no wide-ISA copy of a shared inline function can be
#    linked into code that runs on an older CPU.
#  - "dispatch: <area> on <isa>": the net, audio and pipeline tests with S3GAZE_ISA forcing
#    each table in turn (a table this CPU cannot run is reported and the best one runs: the
#    test "dispatch: the active table is the forced or the best one" says which).
if(NOT S3GAZE_DEV_DISPATCH)
  return()
endif()
find_program(S3GAZE_NM NAMES nm)
# Not in sanitizer builds: at their -O1 the per-ISA objects keep out-of-line copies of
# xsimd's arch-specific templates (xsimd::fma<float, xsimd::sse2>, ...), which this check would
# flag; the optimised dispatched build (scripts/test.sh, release stage) runs it.
if(S3GAZE_NM AND NOT CMAKE_CROSSCOMPILING AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  set(_objs "")
  foreach(_isa sse2 avx2 avx512 avx512bf16)
    list(APPEND _objs "$<TARGET_OBJECTS:s3gaze_dispatch_${_isa}>")
  endforeach()
  add_test(NAME "dispatch: symbols"
    COMMAND ${CMAKE_COMMAND} -DNM=${S3GAZE_NM} "-DOBJS=${_objs}"
            -P ${PROJECT_SOURCE_DIR}/cmake/check_dispatch_symbols.cmake)
  set_tests_properties("dispatch: symbols" PROPERTIES LABELS dispatch)
endif()
set(S3GAZE_DISPATCH_FORCED_AREAS "net;audio;pipeline" CACHE STRING "Test folders run once per forced ISA")
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  return()  # sanitizer builds run every test once, on the best table
endif()
foreach(_isa sse2 avx2 avx512 avx512bf16)
  foreach(_area IN LISTS S3GAZE_DISPATCH_FORCED_AREAS)
    if(TARGET test_${_area})
      add_test(NAME "dispatch: ${_area} on ${_isa}" COMMAND test_${_area}
               WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties("dispatch: ${_area} on ${_isa}" PROPERTIES
        ENVIRONMENT "S3GAZE_ISA=${_isa}" LABELS "dispatch;forced" TIMEOUT 900)
    endif()
  endforeach()
endforeach()
