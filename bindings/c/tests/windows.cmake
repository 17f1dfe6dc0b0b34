# SPDX-License-Identifier: MIT
# "bindings: windows dll under wine": configures a mingw-w64 build of the C API (s3gaze.dll)
# and its tests in a sub-build, builds it and runs its ctest under wine.
find_program(S3GAZE_MINGW_CXX x86_64-w64-mingw32-g++-posix)
find_program(S3GAZE_WINE wine)
if(S3GAZE_MINGW_CXX AND S3GAZE_WINE)
  add_test(NAME "bindings: windows dll under wine"
    COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/windows
            -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_LIST_DIR}/run_windows.cmake)
  set_tests_properties("bindings: windows dll under wine" PROPERTIES LABELS "bindings;windows" TIMEOUT 1800)
else()
  message(STATUS "s3gaze bindings: mingw-w64 or wine not found; the Windows test is not registered")
endif()
