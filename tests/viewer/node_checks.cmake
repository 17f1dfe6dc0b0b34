# SPDX-License-Identifier: MIT
# Node-side checks of the exporters and the viewer, as CTest tests.
# Include from tests/CMakeLists.txt after the per-folder loop:
#   include(${CMAKE_CURRENT_SOURCE_DIR}/viewer/node_checks.cmake)
# Needs: node, `npm ci` run in viewer/ (three, esbuild, gltf-validator, playwright-core) and
# Debian's chromium. When node is missing the tests are not added (a status message says so);
# when viewer/node_modules is missing they are added and FAIL, so CI cannot pass silently.
find_program(S3GAZE_NODE_EXECUTABLE node)
if(NOT TARGET test_export)
  return()
endif()
if(NOT S3GAZE_NODE_EXECUTABLE)
  message(STATUS "s3gaze: node not found; glTF validator and viewer browser tests not added")
  return()
endif()
set(_s3_fx ${CMAKE_CURRENT_BINARY_DIR}/export_fixture)
add_test(NAME "export: write node-side fixtures" COMMAND test_export "[export-fixture]")
set_tests_properties("export: write node-side fixtures" PROPERTIES
  ENVIRONMENT "S3GAZE_EXPORT_FIXTURE_DIR=${_s3_fx}" FIXTURES_SETUP s3gaze_export_files LABELS export TIMEOUT 120)
add_test(NAME "export: Khronos glTF validator"
  COMMAND ${S3GAZE_NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/export/validate_gltf.mjs
          ${_s3_fx}/fixture.gltf ${_s3_fx}/fixture.glb ${_s3_fx}/fixture_embedded.gltf)
set_tests_properties("export: Khronos glTF validator" PROPERTIES
  FIXTURES_REQUIRED s3gaze_export_files LABELS export TIMEOUT 300)
add_test(NAME "viewer: headless Chromium"
  COMMAND ${S3GAZE_NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/viewer/viewer_test.mjs ${_s3_fx}
          --anim fixture.json --shot ${_s3_fx}/viewer_screenshot.png)
set_tests_properties("viewer: headless Chromium" PROPERTIES
  FIXTURES_REQUIRED s3gaze_export_files LABELS viewer TIMEOUT 300 RUN_SERIAL ON)
add_test(NAME "viewer: bundled page matches viewer/src"
  COMMAND ${S3GAZE_NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/viewer/build.mjs --check)
set_tests_properties("viewer: bundled page matches viewer/src" PROPERTIES LABELS viewer TIMEOUT 300)

# The demo's own output: `s3gaze demo` writes every format and viewer.html (animation
# embedded); the Khronos validator checks its glTF/GLB and headless Chromium plays it.
if(TARGET s3gaze_tool)
  set(_s3_demo ${CMAKE_CURRENT_BINARY_DIR}/demo_out)
  add_test(NAME "demo: s3gaze demo writes every output"
    COMMAND $<TARGET_FILE:s3gaze_tool> demo -o ${_s3_demo} -q)
  set_tests_properties("demo: s3gaze demo writes every output" PROPERTIES
    FIXTURES_SETUP s3gaze_demo_files LABELS demo TIMEOUT 300)
  add_test(NAME "export: Khronos glTF validator on the demo"
    COMMAND ${S3GAZE_NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/export/validate_gltf.mjs
            ${_s3_demo}/demo.gltf ${_s3_demo}/demo.glb)
  set_tests_properties("export: Khronos glTF validator on the demo" PROPERTIES
    FIXTURES_REQUIRED s3gaze_demo_files LABELS export TIMEOUT 300)
  add_test(NAME "viewer: demo output in headless Chromium"
    COMMAND ${S3GAZE_NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/viewer/viewer_test.mjs ${_s3_demo}
            --anim demo.json --shot ${_s3_demo}/viewer_screenshot.png)
  set_tests_properties("viewer: demo output in headless Chromium" PROPERTIES
    FIXTURES_REQUIRED s3gaze_demo_files LABELS viewer TIMEOUT 300 RUN_SERIAL ON)
endif()

# A user's own output: `s3gaze animate` on a three-agent scene with a moving hotspot writes
# the page (.html); the browser test checks it, the query-string override (over a local http
# server on 127.0.0.1), the file picker, orbit and zoom (tests/viewer/user_page_test.mjs).
if(TARGET s3gaze_tool)
  set(_s3_user ${CMAKE_CURRENT_BINARY_DIR}/viewer_user_page)
  add_test(NAME "viewer: s3gaze animate writes a user's page (.html)"
    COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:s3gaze_tool> -DSRC=${PROJECT_SOURCE_DIR} -DDIR=${_s3_user}
            -P ${PROJECT_SOURCE_DIR}/tests/viewer/make_user_page.cmake)
  set_tests_properties("viewer: s3gaze animate writes a user's page (.html)" PROPERTIES
    FIXTURES_SETUP s3gaze_user_page LABELS viewer TIMEOUT 300)
  add_test(NAME "viewer: a user's three-agent page in headless Chromium, query string and file picker"
    COMMAND ${S3GAZE_NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/viewer/user_page_test.mjs ${_s3_user}
            --shot ${_s3_user}/user_page.png)
  set_tests_properties("viewer: a user's three-agent page in headless Chromium, query string and file picker" PROPERTIES
    FIXTURES_REQUIRED s3gaze_user_page LABELS viewer TIMEOUT 300 RUN_SERIAL ON)
endif()
