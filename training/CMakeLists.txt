# The training kit (not installed): the gaze and head teachers, the synthetic dialogue
# generator, the realism statistics (training/s3gaze/training/*.hpp, namespace s3gaze::gaze /
# s3gaze::motion as before, generated fit headers in s3gaze::training) and the training tool
# `s3gaze-train` (training/tools/: dump_features). Used by models/recipes and the tests.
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
endif()
