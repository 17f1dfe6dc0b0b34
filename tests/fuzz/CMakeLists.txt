# SPDX-License-Identifier: MIT
# libFuzzer targets: one executable per fuzz_<name>.cpp (clang only). Run by scripts/fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "S3GAZE_BUILD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()
file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS _fuzzers)
  get_filename_component(_name ${src} NAME_WE)
  add_executable(${_name} ${src})
  target_link_libraries(${_name} PRIVATE s3gaze::io)
  target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${_name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g)
  target_link_options(${_name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
