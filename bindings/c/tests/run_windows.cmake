# SPDX-License-Identifier: MIT
# Driven by "bindings: windows dll under wine" (windows.cmake): SRC, WORK, GENERATOR.
set(ENV{WINEPREFIX} ${WORK}/wineprefix)
set(ENV{WINEDEBUG} -all)
set(ENV{WINEDLLOVERRIDES} "mscoree,mshtml=")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC} -B ${WORK}/build -G ${GENERATOR}
                  --toolchain ${SRC}/bindings/c/tests/mingw-w64.cmake
                  -DCMAKE_BUILD_TYPE=Release -DS3GAZE_BUILD_TESTS=OFF -DS3GAZE_BUILD_EXAMPLES=OFF
                  -DS3GAZE_BUILD_HEADER_CHECK=OFF -DS3GAZE_INSTALL=OFF -DS3GAZE_BUILD_BINDINGS=ON
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the mingw-w64 build failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/build --target capi_test_c capi_reference RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building s3gaze.dll and the C test with mingw-w64 failed")
endif()
if(NOT EXISTS ${WORK}/build/lib/s3gaze.dll)
  message(FATAL_ERROR "no s3gaze.dll in ${WORK}/build/lib")
endif()
execute_process(COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${WORK}/build/bindings -R "bindings: c " --no-tests=error --output-on-failure RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the C API tests failed under wine")
endif()
