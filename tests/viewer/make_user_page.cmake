# SPDX-License-Identifier: MIT
# The files tests/viewer/user_page_test.mjs opens, written by the tool as a user would:
#   s3gaze animate three_agents/scene.json -o DIR/three.html    (the page, audio embedded)
#   s3gaze animate three_agents/scene.json -o DIR/three.json    (the same animation)
#   s3gaze animate examples/data/demo/scene.json -o DIR/two.json  + DIR/two.wav (for ?anim=)
# Inputs: TOOL, SRC (source tree), DIR.
file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})
foreach(step "${SRC}/tests/viewer/three_agents/scene.json;${DIR}/three.html"
             "${SRC}/tests/viewer/three_agents/scene.json;${DIR}/three.json"
             "${SRC}/examples/data/demo/scene.json;${DIR}/two.json")
  list(GET step 0 scene)
  list(GET step 1 out)
  execute_process(COMMAND ${TOOL} animate ${scene} -o ${out} RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "s3gaze animate ${scene} -o ${out}: exit ${rc}\n${o}\n${e}")
  endif()
  message(STATUS "${o}${e}")
endforeach()
file(COPY_FILE ${SRC}/examples/data/demo/alice.wav ${DIR}/two.wav)
