# SPDX-License-Identifier: MIT
# The training kit (not installed): the gaze and head teachers, the synthetic dialogue
# generator, the realism statistics (training/s3gaze/training/*.hpp, namespace s3gaze::gaze /
# s3gaze::motion as before, generated fit headers in s3gaze::training) and the training tool
# `s3gaze-train` (training/tools/: dump_features, stats). Used by models/recipes and the tests.
add_library(s3gaze_training INTERFACE)
add_library(s3gaze::training ALIAS s3gaze_training)
target_include_directories(s3gaze_training INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(s3gaze_training INTERFACE s3gaze::s3gaze)

# s3gaze-train: the training tool, with the command framework of the s3gaze tool.
if(S3GAZE_HAS_IO AND S3GAZE_BUILD_EXAMPLES)
  file(GLOB _train_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
  add_executable(s3gaze_train_tool ${_train_srcs})
  set_target_properties(s3gaze_train_tool PROPERTIES OUTPUT_NAME s3gaze-train
                        RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  target_include_directories(s3gaze_train_tool PRIVATE ${PROJECT_SOURCE_DIR}/examples/s3gaze)
  target_link_libraries(s3gaze_train_tool PRIVATE s3gaze::training s3gaze::io s3gaze_dev_flags)
  target_compile_definitions(s3gaze_train_tool PRIVATE
    S3GAZE_HUMAN_TIMING_TARGETS="${PROJECT_SOURCE_DIR}/models/data/human_timing_targets.json")
endif()

# Header hygiene for the training kit, as cmake/header_check.cmake does for include/: each header
# on its own, twice, with -fno-exceptions -fno-rtti and warnings as errors.
if(S3GAZE_BUILD_HEADER_CHECK)
  file(GLOB _train_headers CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/s3gaze/training/*.hpp)
  set(_train_check_srcs)
  foreach(h IN LISTS _train_headers)
    string(MAKE_C_IDENTIFIER "${h}" _id)
    set(_src ${CMAKE_CURRENT_BINARY_DIR}/header_check/${_id}.cpp)
    set(_content "#include <${h}>\n#include <${h}>  // include guard / pragma once works\n")
    if(EXISTS ${_src})
      file(READ ${_src} _old)
    else()
      set(_old "")
    endif()
    if(NOT _old STREQUAL _content)
      file(WRITE ${_src} "${_content}")
    endif()
    list(APPEND _train_check_srcs ${_src})
  endforeach()
  add_library(header_check_training OBJECT ${_train_check_srcs})
  target_link_libraries(header_check_training PRIVATE s3gaze::training)
  target_compile_options(header_check_training PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Werror -O0> -fno-exceptions -fno-rtti)
endif()
