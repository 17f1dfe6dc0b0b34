# SPDX-License-Identifier: MIT
# "bindings: csharp ...": S3Gaze.cs and its test program compiled with mono's mcs, run with mono
# against this build's libs3gaze.so (found through LD_LIBRARY_PATH).
find_program(S3GAZE_MCS mcs)
find_program(S3GAZE_MONO mono)
if(S3GAZE_MCS AND S3GAZE_MONO)
  set(_cs ${CMAKE_CURRENT_BINARY_DIR}/csharp)
  file(MAKE_DIRECTORY ${_cs})
  add_test(NAME "bindings: csharp compile (mcs)"
    COMMAND ${S3GAZE_MCS} -langversion:7.2 -warnaserror+ -out:${_cs}/S3GazeTest.exe
            ${CMAKE_CURRENT_LIST_DIR}/S3Gaze.cs ${CMAKE_CURRENT_LIST_DIR}/tests/S3GazeTest.cs)
  set_tests_properties("bindings: csharp compile (mcs)" PROPERTIES FIXTURES_SETUP cs_exe LABELS "bindings;csharp")
  add_test(NAME "bindings: csharp streams a WAV, frames equal the C API's; Unity frame conversion; live scene; face scan off"
    COMMAND ${S3GAZE_MONO} ${_cs}/S3GazeTest.exe ${PROJECT_SOURCE_DIR}/examples/data/demo/scene.json
            ${CMAKE_CURRENT_BINARY_DIR}/c/work/reference_7.bin ${CMAKE_CURRENT_BINARY_DIR}/c/work/reference_7_noscan.bin)
  set_tests_properties("bindings: csharp streams a WAV, frames equal the C API's; Unity frame conversion; live scene; face scan off" PROPERTIES
    FIXTURES_REQUIRED "cs_exe;capi_ref" LABELS "bindings;csharp" TIMEOUT 600
    ENVIRONMENT "LD_LIBRARY_PATH=$<TARGET_FILE_DIR:s3gaze_capi>")
  add_test(NAME "bindings: csharp readme example"
    COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md "-DHEADING=C# (Unity, mono)" -DFENCE=csharp
            -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${_cs}/readme -DMCS=${S3GAZE_MCS} -DMONO=${S3GAZE_MONO}
            -DCS=${CMAKE_CURRENT_LIST_DIR}/S3Gaze.cs -DLIBDIR=$<TARGET_FILE_DIR:s3gaze_capi>
            -P ${PROJECT_SOURCE_DIR}/bindings/readme_example.cmake)
  set_tests_properties("bindings: csharp readme example" PROPERTIES LABELS "bindings;csharp")
else()
  message(STATUS "s3gaze bindings: mono (mcs, mono) not found; the C# tests are not registered")
endif()
