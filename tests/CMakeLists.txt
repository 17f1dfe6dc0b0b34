# SPDX-License-Identifier: MIT
# One Catch2 test binary per folder under tests/ (test_<folder>), discovered into CTest.
if(NOT TARGET Catch2::Catch2)
  find_package(Catch2 2.13 REQUIRED)
endif()
include(Catch)

add_library(s3gaze_test_main STATIC support/catch_main.cpp)
target_link_libraries(s3gaze_test_main PUBLIC Catch2::Catch2 s3gaze::io s3gaze_dev_flags)
target_link_libraries(s3gaze_test_main PUBLIC s3gaze_test_weights s3gaze::training)
target_include_directories(s3gaze_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(s3gaze_test_main PUBLIC
  S3GAZE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  S3GAZE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  S3GAZE_ASSERT_MODE=2)
if(TARGET s3gaze_tool)
  target_compile_definitions(s3gaze_test_main PUBLIC S3GAZE_TOOL_PATH="$<TARGET_FILE:s3gaze_tool>")
endif()
if(TARGET s3gaze_train_tool)
  target_compile_definitions(s3gaze_test_main PUBLIC S3GAZE_TRAIN_TOOL_PATH="$<TARGET_FILE:s3gaze_train_tool>")
endif()

set(S3GAZE_TEST_AREAS "" CACHE STRING "Only build these test folders (empty = all)")
file(GLOB _entries RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area IN LISTS _entries)
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area} OR area MATCHES "^(support|data|consumer|fuzz|embedded|assert_modes|compile_fail)$")
    continue()
  endif()
  if(S3GAZE_TEST_AREAS AND NOT area IN_LIST S3GAZE_TEST_AREAS)
    continue()
  endif()
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(NOT _srcs)
    continue()
  endif()
  # catch_discover_tests splits a test name at ';' (a CMake list), so a case named with one
  # would be registered under a prefix that matches nothing and "pass" without running.
  foreach(_src IN LISTS _srcs)
    file(STRINGS ${_src} _semi REGEX "TEST_CASE\\(\"[^\"]*;")
    if(_semi)
      message(FATAL_ERROR "${_src}: a TEST_CASE name contains ';' (CTest would not run it): ${_semi}")
    endif()
  endforeach()
  add_executable(test_${area} ${_srcs})
  target_link_libraries(test_${area} PRIVATE s3gaze_test_main)
  if(TARGET s3gaze_tool)
    add_dependencies(test_${area} s3gaze_tool)
  endif()
  if(TARGET s3gaze_train_tool)
    add_dependencies(test_${area} s3gaze_train_tool)
  endif()
  if(area STREQUAL "export")  # io::write_viewer_html tests use the page
    target_link_libraries(test_${area} PRIVATE s3gaze_viewer_page)
    add_dependencies(test_${area} s3gaze_viewer_page_gen)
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

# Repository basics (tests/docs/): the names docs/architecture.md cites exist, markdown links
# resolve, and the version is the same everywhere. Scripts only; a few seconds in all.
if(NOT CMAKE_CROSSCOMPILING)
  find_program(S3GAZE_PYTHON3 NAMES python3 HINTS /usr/bin NO_CACHE)
  if(S3GAZE_PYTHON3)
    add_test(NAME "docs: architecture.md names exist"
      COMMAND ${S3GAZE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_architecture.py ${PROJECT_SOURCE_DIR})
    add_test(NAME "docs: markdown links resolve"
      COMMAND ${S3GAZE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_links.py ${PROJECT_SOURCE_DIR})
    set_tests_properties("docs: architecture.md names exist" "docs: markdown links resolve"
      PROPERTIES LABELS docs TIMEOUT 60)
  endif()
  if(TARGET s3gaze_tool)
    add_test(NAME "docs: one version everywhere"
      COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DTOOL=$<TARGET_FILE:s3gaze_tool>
              -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_version.cmake)
    set_tests_properties("docs: one version everywhere" PROPERTIES LABELS docs TIMEOUT 60)
  endif()
  # docs/models.md's human-timing table equals what models/recipes/human_timing_table.py measures
  # now (s3gaze animate + s3gaze-train stats on the demo and the realism test's dialogue, which
  # it shares with test_realism in this directory: about a minute to synthesise, then seconds).
  if(S3GAZE_PYTHON3 AND TARGET s3gaze_tool AND TARGET s3gaze_train_tool)
    add_test(NAME "docs: human-timing table is current"
      COMMAND ${S3GAZE_PYTHON3} ${PROJECT_SOURCE_DIR}/models/recipes/human_timing_table.py --check
              --bin $<TARGET_FILE_DIR:s3gaze_tool> --work ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties("docs: human-timing table is current" PROPERTIES LABELS docs TIMEOUT 600)
  endif()
endif()

# Compile-only checks of the configuration contract, GCC and Clang (tests/compile_fail/).
if(NOT CMAKE_CROSSCOMPILING)
  include(${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/compile_checks.cmake)
endif()

# examples/custom_policy.cpp swaps an aversion policy, a state machine and a head-contribution
# IK on the full pipeline and checks what each swap changes (exits 1 when a check fails).
if(TARGET example_custom_policy)
  add_test(NAME "pipeline: example_custom_policy (three slot swaps on the full animator)"
    COMMAND example_custom_policy ${PROJECT_SOURCE_DIR}/examples/data/demo/scene.json)
  set_tests_properties("pipeline: example_custom_policy (three slot swaps on the full animator)"
    PROPERTIES LABELS pipeline TIMEOUT 600)
endif()

# Every C++ block of README.md compiles and runs on the shipped dialogue (tests/readme/).
if(S3GAZE_BUILD_API_EXAMPLES AND NOT CMAKE_CROSSCOMPILING)
  include(${CMAKE_CURRENT_SOURCE_DIR}/readme/readme.cmake)
endif()

# Embedded (docs/embedded.md): pipeline<embedded_config> on the host equals default_config
# (tests/embedded/test_embedded_config.cpp), and the Cortex-M7 image under qemu-system-arm
# matches the host build of the same configuration (tests/embedded/qemu_compare.cmake; needs
# arm-none-eabi-g++ and qemu-system-arm, scripts/deps.sh installs both).
if(NOT CMAKE_CROSSCOMPILING AND (NOT S3GAZE_TEST_AREAS OR "embedded" IN_LIST S3GAZE_TEST_AREAS))
  add_executable(test_embedded_config embedded/test_embedded_config.cpp)
  target_link_libraries(test_embedded_config PRIVATE s3gaze_test_main)
  target_compile_definitions(test_embedded_config PRIVATE S3GAZE_NET_NO_SIMD)
  catch_discover_tests(test_embedded_config TEST_PREFIX "embedded: "
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES LABELS embedded TIMEOUT 600)
  add_executable(embedded_host_reference embedded/host_reference.cpp)
  target_link_libraries(embedded_host_reference PRIVATE s3gaze::io s3gaze_dev_flags)
  target_compile_definitions(embedded_host_reference PRIVATE S3GAZE_NET_NO_SIMD)
  find_program(S3GAZE_ARM_GXX arm-none-eabi-g++)
  find_program(S3GAZE_QEMU_SYSTEM_ARM qemu-system-arm)
  if(S3GAZE_ARM_GXX AND S3GAZE_QEMU_SYSTEM_ARM)
    add_test(NAME "embedded-qemu: Cortex-M7 image streams a clip, frames match the host build"
      COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/embedded_qemu
              -DHOST=$<TARGET_FILE:embedded_host_reference> -DQEMU=${S3GAZE_QEMU_SYSTEM_ARM} -DSECONDS=14
              -P ${CMAKE_CURRENT_SOURCE_DIR}/embedded/qemu_compare.cmake)
    set_tests_properties("embedded-qemu: Cortex-M7 image streams a clip, frames match the host build"
      PROPERTIES LABELS embedded TIMEOUT 600)
  else()
    message(STATUS "embedded-qemu test skipped: arm-none-eabi-g++ or qemu-system-arm not found")
  endif()
endif()

# io::audio_reader without libsndfile, for the test of what a WAV-only build says about FLAC
# (tests/audio/test_audio_file.cpp).
if(TARGET test_audio AND NOT CMAKE_CROSSCOMPILING)  # the probe is run by the test, natively
  add_executable(nosndfile_probe support/nosndfile_probe.cpp)
  target_link_libraries(nosndfile_probe PRIVATE s3gaze::io)
  add_dependencies(test_audio nosndfile_probe)
  target_compile_definitions(test_audio PRIVATE S3GAZE_NOSNDFILE_PROBE="$<TARGET_FILE:nosndfile_probe>")
endif()

# Run-time ISA dispatch: symbol check and the net/audio/pipeline tests per forced ISA.
include(${PROJECT_SOURCE_DIR}/cmake/dispatch_tests.cmake)
