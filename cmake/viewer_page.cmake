# SPDX-License-Identifier: MIT
# The viewer page for programs of this build (the s3gaze tool, the export tests): the committed
# bundle viewer/dist/viewer.html (built from viewer/src by node viewer/build.mjs; the CTest
# "viewer: bundled page matches viewer/src" checks it is current) turned into a header in the
# build tree. Needs no node: a fresh clone builds the tool as it is. Link s3gaze_viewer_page
# and include <s3gaze_viewer_page.hpp>.
set(_vp_in ${PROJECT_SOURCE_DIR}/viewer/dist/viewer.html)
set(_vp_dir ${PROJECT_BINARY_DIR}/generated/viewer)
set(_vp_out ${_vp_dir}/s3gaze_viewer_page.hpp)
add_custom_command(OUTPUT ${_vp_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_vp_dir}
  COMMAND ${CMAKE_COMMAND} -DIN=${_vp_in} -DOUT=${_vp_out} -P ${PROJECT_SOURCE_DIR}/cmake/embed_viewer_page.cmake
  DEPENDS ${_vp_in} ${PROJECT_SOURCE_DIR}/cmake/embed_viewer_page.cmake
  COMMENT "Embedding viewer/dist/viewer.html")
add_custom_target(s3gaze_viewer_page_gen DEPENDS ${_vp_out})
add_library(s3gaze_viewer_page INTERFACE)
target_include_directories(s3gaze_viewer_page INTERFACE ${_vp_dir})
add_dependencies(s3gaze_viewer_page s3gaze_viewer_page_gen)
