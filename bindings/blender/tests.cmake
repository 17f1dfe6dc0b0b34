# SPDX-License-Identifier: MIT
# "bindings: blender add-on ...": the add-on in headless Blender (Debian's blender 3.4), checked
# against the s3gaze tool's JSON (bindings/blender/tests/test_blender.py).
find_program(S3GAZE_BLENDER blender)
if(S3GAZE_BLENDER AND TARGET s3gaze_tool)
  add_test(NAME "bindings: blender add-on keys match the tool's JSON (two rolled Rigify-like rigs, Z up)"
    COMMAND ${S3GAZE_BLENDER} -b --factory-startup --python-exit-code 1 --python ${CMAKE_CURRENT_LIST_DIR}/tests/test_blender.py
            -- $<TARGET_FILE:s3gaze_tool> ${PROJECT_SOURCE_DIR}/examples/data/demo ${CMAKE_CURRENT_BINARY_DIR}/blender-work)
  set_tests_properties("bindings: blender add-on keys match the tool's JSON (two rolled Rigify-like rigs, Z up)" PROPERTIES
    ENVIRONMENT "S3GAZE_LIBRARY=$<TARGET_FILE:s3gaze_capi>;PYTHONPATH=${PROJECT_SOURCE_DIR}/bindings/python;PYTHONDONTWRITEBYTECODE=1"
    LABELS "bindings;blender" TIMEOUT 900)
else()
  message(STATUS "s3gaze bindings: blender (or the tool) not found; the Blender test is not registered")
endif()
