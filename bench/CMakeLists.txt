# SPDX-License-Identifier: MIT
# One Google Benchmark program per bench/bench_<area>.cpp.
find_package(benchmark REQUIRED)
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS _benches)
  get_filename_component(_name ${src} NAME_WE)
  add_executable(${_name} ${src})
  target_link_libraries(${_name} PRIVATE s3gaze::io s3gaze_dev_flags benchmark::benchmark)
  target_link_libraries(${_name} PRIVATE s3gaze_test_weights)
  target_compile_definitions(${_name} PRIVATE S3GAZE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()
