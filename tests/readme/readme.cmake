# SPDX-License-Identifier: MIT
# Every ```cpp block of README.md, compiled as it stands (one translation unit per block,
# extracted at configure time into the build tree) and run as `PROGRAM SCENE.json OUT` on the
# shipped dialogue in both audio modes: one WAV per agent (scene.json) and one mix + RTTM
# (scene_mix.json). Include from tests/CMakeLists.txt; skipped when S3GAZE_BUILD_API_EXAMPLES
# is OFF (the asan preset: these are compile-heavy and run no code the other tests do not).
set(_readme ${PROJECT_SOURCE_DIR}/README.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_readme})
file(READ ${_readme} _text)
set(_dir ${CMAKE_CURRENT_BINARY_DIR}/readme)
file(MAKE_DIRECTORY ${_dir})
set(_open "```cpp\n")
set(_count 0)
while(TRUE)
  string(FIND "${_text}" "${_open}" _at)
  if(_at EQUAL -1)
    break()
  endif()
  string(LENGTH "${_open}" _ol)
  math(EXPR _start "${_at} + ${_ol}")
  string(SUBSTRING "${_text}" ${_start} -1 _text)
  string(FIND "${_text}" "\n```" _end)
  if(_end EQUAL -1)
    message(FATAL_ERROR "README.md: a ```cpp block is not closed")
  endif()
  math(EXPR _end "${_end} + 1")
  string(SUBSTRING "${_text}" 0 ${_end} _code)
  string(SUBSTRING "${_text}" ${_end} -1 _text)
  math(EXPR _count "${_count} + 1")
  # written only when it changed (configure_file COPYONLY), so an unrelated README edit
  # rebuilds nothing
  file(WRITE ${_dir}/block_${_count}.cpp.in "${_code}")
  configure_file(${_dir}/block_${_count}.cpp.in ${_dir}/block_${_count}.cpp COPYONLY)
  add_executable(readme_block_${_count} ${_dir}/block_${_count}.cpp)
  target_link_libraries(readme_block_${_count} PRIVATE s3gaze::io s3gaze_dev_flags)
  foreach(_scene scene scene_mix)
    set(_name "readme: C++ block ${_count} runs on ${_scene}.json")
    add_test(NAME "${_name}"
      COMMAND readme_block_${_count} ${PROJECT_SOURCE_DIR}/examples/data/demo/${_scene}.json
              ${_dir}/block_${_count}_${_scene}.json)
    set_tests_properties("${_name}" PROPERTIES LABELS readme TIMEOUT 300)
  endforeach()
endwhile()
if(_count LESS 4)
  message(FATAL_ERROR "README.md: expected at least 4 ```cpp blocks (API section), found ${_count}")
endif()
# The outputs are real animations of the whole dialogue (the JSON each block wrote).
add_test(NAME "readme: the blocks' outputs are whole animations"
  COMMAND ${CMAKE_COMMAND} -DDIR=${_dir} -DCOUNT=${_count} -P ${CMAKE_CURRENT_LIST_DIR}/check_outputs.cmake)
set(_deps "")
foreach(_i RANGE 1 ${_count})
  list(APPEND _deps "readme: C++ block ${_i} runs on scene.json" "readme: C++ block ${_i} runs on scene_mix.json")
endforeach()
set_tests_properties("readme: the blocks' outputs are whole animations" PROPERTIES LABELS readme DEPENDS "${_deps}")

# The Quick start block's `bash scripts/setup.sh` as a user types it (with setup.sh's
# --no-deps --build-dir for this already built tree) writes every file the README lists
# (tests/readme/check_quick_start.py).
if(TARGET s3gaze_tool)
  find_program(S3GAZE_PYTHON3 NAMES python3 HINTS /usr/bin NO_CACHE)
  if(S3GAZE_PYTHON3)
    set(_name "readme: Quick start's scripts/setup.sh writes every file the README lists")
    add_test(NAME "${_name}"
      COMMAND ${S3GAZE_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/check_quick_start.py ${PROJECT_SOURCE_DIR}
              ${PROJECT_BINARY_DIR} ${_dir}/quick_start)
    set_tests_properties("${_name}" PROPERTIES LABELS readme TIMEOUT 600)
  endif()
endif()
