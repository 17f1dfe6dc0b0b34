# Builds tests/consumer twice: through find_package on an installed copy, and through
# add_subdirectory. Inputs: SRC (s3gaze source), WORK (scratch dir), GENERATOR.
file(REMOVE_RECURSE ${WORK})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
# 1. install s3gaze (headers only; no tests) into WORK/prefix
run(${CMAKE_COMMAND} -S ${SRC} -B ${WORK}/lib -G ${GENERATOR} -DS3GAZE_BUILD_TESTS=OFF
    -DS3GAZE_BUILD_EXAMPLES=OFF -DS3GAZE_BUILD_HEADER_CHECK=OFF -DS3GAZE_INSTALL=ON
    -DCMAKE_INSTALL_PREFIX=${WORK}/prefix)
run(${CMAKE_COMMAND} --install ${WORK}/lib)
# 2. find_package
run(${CMAKE_COMMAND} -S ${SRC}/tests/consumer -B ${WORK}/pkg -G ${GENERATOR}
    -DS3GAZE_CONSUME=package -DCMAKE_PREFIX_PATH=${WORK}/prefix)
run(${CMAKE_COMMAND} --build ${WORK}/pkg)
run(${WORK}/pkg/app)
# 3. add_subdirectory
run(${CMAKE_COMMAND} -S ${SRC}/tests/consumer -B ${WORK}/sub -G ${GENERATOR}
    -DS3GAZE_CONSUME=subdir -DS3GAZE_SRC=${SRC})
run(${CMAKE_COMMAND} --build ${WORK}/sub)
run(${WORK}/sub/app)
message(STATUS "consumer project built and ran through find_package and add_subdirectory")
