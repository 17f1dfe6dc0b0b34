# SPDX-License-Identifier: MIT
# "bindings: python ...": pytest (Debian's python3-pytest) over the C API library of this build,
# and the documented offline pip install into a venv.
find_program(S3GAZE_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT S3GAZE_SYSTEM_PYTHON)
  find_program(S3GAZE_SYSTEM_PYTHON python3)
endif()
if(S3GAZE_SYSTEM_PYTHON)
  execute_process(COMMAND ${S3GAZE_SYSTEM_PYTHON} -c "import numpy, pytest" RESULT_VARIABLE _py_ok OUTPUT_QUIET ERROR_QUIET)
endif()
if(S3GAZE_SYSTEM_PYTHON AND _py_ok EQUAL 0 AND TARGET s3gaze_tool)
  set(_env "S3GAZE_LIBRARY=$<TARGET_FILE:s3gaze_capi>" "PYTHONPATH=${CMAKE_CURRENT_LIST_DIR}"
           "S3GAZE_DEMO_DIR=${PROJECT_SOURCE_DIR}/examples/data/demo" "S3GAZE_TOOL=$<TARGET_FILE:s3gaze_tool>"
           "S3GAZE_WORK=${CMAKE_CURRENT_BINARY_DIR}/python-work" "S3GAZE_README=${PROJECT_SOURCE_DIR}/README.md"
           "PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME "bindings: python pytest"
    COMMAND ${S3GAZE_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_LIST_DIR}/tests)
  set_tests_properties("bindings: python pytest" PROPERTIES ENVIRONMENT "${_env}" LABELS "bindings;python" TIMEOUT 900)
  add_test(NAME "bindings: python pip install offline into a venv"
    COMMAND ${CMAKE_COMMAND} -DPYTHON=${S3GAZE_SYSTEM_PYTHON} -DSRC=${CMAKE_CURRENT_LIST_DIR}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/python-venv -DLIB=$<TARGET_FILE:s3gaze_capi>
            -DDEMO=${PROJECT_SOURCE_DIR}/examples/data/demo -P ${CMAKE_CURRENT_LIST_DIR}/tests/pip_install.cmake)
  set_tests_properties("bindings: python pip install offline into a venv" PROPERTIES LABELS "bindings;python" TIMEOUT 600)
else()
  message(STATUS "s3gaze bindings: python3 with numpy and pytest (or the tool) not found; the Python tests are not registered")
endif()
