# SPDX-License-Identifier: MIT
# A tiny project that uses s3gaze the way a game studio would.
#   -DS3GAZE_CONSUME=package  find_package(s3gaze CONFIG REQUIRED) (CMAKE_PREFIX_PATH = install)
#   -DS3GAZE_CONSUME=subdir   add_subdirectory(<s3gaze source>) with -DS3GAZE_SRC=...
cmake_minimum_required(VERSION 3.25)
project(s3gaze_consumer LANGUAGES CXX)
if(S3GAZE_CONSUME STREQUAL "subdir")
  add_subdirectory(${S3GAZE_SRC} s3gaze)
else()
  find_package(s3gaze CONFIG REQUIRED)
endif()
add_executable(app main.cpp)
target_link_libraries(app PRIVATE s3gaze::s3gaze)
target_compile_options(app PRIVATE -fno-exceptions -fno-rtti)
if(TARGET s3gaze::dispatch)
  # a portable build (no -m flags) that runs the CPU's widest kernels
  add_executable(app_dispatch main_dispatch.cpp)
  target_link_libraries(app_dispatch PRIVATE s3gaze::dispatch)
  target_compile_options(app_dispatch PRIVATE -fno-exceptions -fno-rtti)
endif()
if(TARGET s3gaze::io)
  add_executable(app_io main_io.cpp)
  target_link_libraries(app_io PRIVATE s3gaze::io)
endif()
