# One Catch2 test binary per folder under tests/ (test_<folder>), discovered into CTest.
if(NOT TARGET Catch2::Catch2)
  find_package(Catch2 2.13 REQUIRED)
endif()
include(Catch)

add_library(s3gaze_test_main STATIC support/catch_main.cpp)
target_link_libraries(s3gaze_test_main PUBLIC Catch2::Catch2 s3gaze::io s3gaze_dev_flags)
target_include_directories(s3gaze_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(s3gaze_test_main PUBLIC
  S3GAZE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  S3GAZE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  S3GAZE_ASSERT_MODE=2)
if(TARGET s3gaze_tool)
  target_compile_definitions(s3gaze_test_main PUBLIC S3GAZE_TOOL_PATH="$<TARGET_FILE:s3gaze_tool>")
endif()

set(S3GAZE_TEST_AREAS "" CACHE STRING "Only build these test folders (empty = all)")
file(GLOB _entries RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area IN LISTS _entries)
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area} OR area MATCHES "^(support|data|consumer|fuzz|embedded|assert_modes)$")
    continue()
  endif()
  if(S3GAZE_TEST_AREAS AND NOT area IN_LIST S3GAZE_TEST_AREAS)
    continue()
  endif()
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(NOT _srcs)
    continue()
  endif()
  add_executable(test_${area} ${_srcs})
  target_link_libraries(test_${area} PRIVATE s3gaze_test_main)
  if(TARGET s3gaze_tool)
    add_dependencies(test_${area} s3gaze_tool)
  endif()
  catch_discover_tests(test_${area} TEST_PREFIX "${area}: "
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES LABELS ${area} TIMEOUT 600)
endforeach()

# The consumer project, built against this tree via add_subdirectory and via an installed
# package found with find_package (tests/consumer/run.cmake drives both).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME "consumer: find_package and add_subdirectory"
    COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer
            -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  set_tests_properties("consumer: find_package and add_subdirectory" PROPERTIES LABELS consumer TIMEOUT 600)
endif()

# Node-side checks: Khronos glTF validator, viewer in headless Chromium (tests/viewer/).
if(NOT CMAKE_CROSSCOMPILING)
  include(${CMAKE_CURRENT_SOURCE_DIR}/viewer/node_checks.cmake)
endif()

# S3GAZE_ASSERT's other modes (the unit tests use THROW): one tiny program per mode, each
# built without exceptions so the mode is the only thing that differs.
foreach(mode none handler abort)
  add_executable(assert_mode_${mode} assert_modes/assert_${mode}.cpp)
  target_link_libraries(assert_mode_${mode} PRIVATE s3gaze::s3gaze)
  target_compile_options(assert_mode_${mode} PRIVATE -fno-exceptions -fno-rtti)
  if(mode STREQUAL "abort")
    # Cross builds run the program through the emulator (its list joined with '|').
    string(REPLACE ";" "|" _emu "${CMAKE_CROSSCOMPILING_EMULATOR}")
    add_test(NAME "core: S3GAZE_ASSERT mode ${mode}"
      COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:assert_mode_${mode}> "-DEMU=${_emu}"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/assert_modes/expect_abort.cmake)
  else()
    add_test(NAME "core: S3GAZE_ASSERT mode ${mode}" COMMAND assert_mode_${mode})
  endif()
  set_tests_properties("core: S3GAZE_ASSERT mode ${mode}" PROPERTIES LABELS core)
endforeach()

# Run-time ISA dispatch: symbol check and the net/audio/pipeline tests per forced ISA.
include(${PROJECT_SOURCE_DIR}/cmake/dispatch_tests.cmake)
