# SPDX-License-Identifier: MIT
# The README's install command, offline: a venv with the system site packages (NumPy), then
# pip install --no-build-isolation of a copy of bindings/python, the library packed from LIB.
# Then the installed module must load its packed copy (S3GAZE_LIBRARY unset) and animate.
file(REMOVE_RECURSE ${WORK})
file(COPY ${SRC}/ DESTINATION ${WORK}/src PATTERN build EXCLUDE PATTERN "*.egg-info" EXCLUDE PATTERN __pycache__ EXCLUDE)
execute_process(COMMAND ${PYTHON} -m venv --system-site-packages ${WORK}/v RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "python3 -m venv failed")
endif()
set(ENV{S3GAZE_LIBRARY} ${LIB})
set(ENV{PIP_NO_INDEX} 1)
execute_process(COMMAND ${WORK}/v/bin/pip install --no-build-isolation --no-index ${WORK}/src RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pip install --no-build-isolation failed")
endif()
unset(ENV{S3GAZE_LIBRARY})
execute_process(COMMAND ${WORK}/v/bin/python -c
  "import s3gaze, sys; p = s3gaze.library_path; print(p); assert p.startswith(sys.prefix), p; a = s3gaze.animate('${DEMO}/scene.json'); print(a.frame_count, a.agent_names); assert a.frame_count > 800"
  WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed module failed")
endif()
