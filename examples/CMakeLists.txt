# SPDX-License-Identifier: MIT
# The s3gaze command-line tool: examples/s3gaze/main.cpp + one cmd_<name>.cpp per subcommand.
file(GLOB _tool_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/s3gaze/*.cpp)
add_executable(s3gaze_tool ${_tool_srcs})
set_target_properties(s3gaze_tool PROPERTIES OUTPUT_NAME s3gaze RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_include_directories(s3gaze_tool PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/s3gaze)
target_link_libraries(s3gaze_tool PRIVATE s3gaze::io s3gaze_dev_flags)
find_package(Threads REQUIRED)
target_link_libraries(s3gaze_tool PRIVATE Threads::Threads s3gaze_viewer_page)
add_dependencies(s3gaze_tool s3gaze_viewer_page_gen)
# `s3gaze demo` finds the shipped dialogue here in the build tree, or in
# <prefix>/share/s3gaze/demo once installed.
target_compile_definitions(s3gaze_tool PRIVATE S3GAZE_DEMO_DIR="${PROJECT_SOURCE_DIR}/examples/data/demo")
if(S3GAZE_INSTALL)
  install(TARGETS s3gaze_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY data/demo/ DESTINATION ${CMAKE_INSTALL_DATADIR}/s3gaze/demo
          PATTERN "make_demo*" EXCLUDE)
endif()

# Short API examples: one executable per examples/*.cpp (example_<name>).
if(S3GAZE_BUILD_API_EXAMPLES)
  file(GLOB _examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  foreach(src IN LISTS _examples)
    get_filename_component(_name ${src} NAME_WE)
    add_executable(example_${_name} ${src})
    target_link_libraries(example_${_name} PRIVATE s3gaze::io s3gaze_dev_flags)
    set_target_properties(example_${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  endforeach()
endif()
