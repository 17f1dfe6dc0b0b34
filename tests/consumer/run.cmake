# SPDX-License-Identifier: MIT
# Builds tests/consumer twice: through find_package on an installed copy, and through
# add_subdirectory. Inputs: SRC (s3gaze source), WORK (scratch dir), GENERATOR.
file(REMOVE_RECURSE ${WORK})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
# 1. install s3gaze (headers, and on x86-64 the compiled s3gaze::dispatch tables; no tests)
# into WORK/prefix
run(${CMAKE_COMMAND} -S ${SRC} -B ${WORK}/lib -G ${GENERATOR} -DS3GAZE_BUILD_TESTS=OFF
    -DS3GAZE_BUILD_EXAMPLES=OFF -DS3GAZE_BUILD_HEADER_CHECK=OFF -DS3GAZE_INSTALL=ON
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=${WORK}/prefix)
run(${CMAKE_COMMAND} --build ${WORK}/lib)
run(${CMAKE_COMMAND} --install ${WORK}/lib)
# 1b. the installed file list: what a shipped game needs, no training kit, no test weights,
# no viewer bundle.
file(GLOB_RECURSE _installed RELATIVE ${WORK}/prefix ${WORK}/prefix/*)
list(LENGTH _installed _n_installed)
foreach(expected include/s3gaze/pipeline/pipeline.hpp include/s3gaze/motion/speech_cues.hpp
                 include/s3gaze/models/aversion_v1.hpp include/s3gaze/models/rhythm_v1.hpp
                 include/s3gaze/models/rhythm_slot_fit.hpp include/s3gaze/models/dwell_fit.hpp)
  list(FIND _installed ${expected} _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "packaging: ${expected} is not installed (${_n_installed} files installed)")
  endif()
endforeach()
set(_forbidden "")
foreach(f IN LISTS _installed)
  get_filename_component(_name ${f} NAME)
  if(_name MATCHES "teacher" OR _name MATCHES "^test_" OR _name MATCHES "viewer_page"
     OR _name MATCHES "three" OR f MATCHES "(^|/)training/" OR _name MATCHES "dump_features")
    list(APPEND _forbidden ${f})
  endif()
endforeach()
if(_forbidden)
  string(REPLACE ";" "\n  " _forbidden "${_forbidden}")
  message(FATAL_ERROR "packaging: the installed tree holds training code, test weights or the viewer bundle:\n  ${_forbidden}")
endif()
message(STATUS "packaging: ${_n_installed} files installed, no teacher, no training kit, no test weights")
# 2. find_package
run(${CMAKE_COMMAND} -S ${SRC}/tests/consumer -B ${WORK}/pkg -G ${GENERATOR}
    -DS3GAZE_CONSUME=package -DCMAKE_PREFIX_PATH=${WORK}/prefix)
run(${CMAKE_COMMAND} --build ${WORK}/pkg)
run(${WORK}/pkg/app)
cmake_host_system_information(RESULT _arch QUERY OS_PLATFORM)
if(_arch MATCHES "^(x86_64|AMD64|amd64)$")
  if(NOT EXISTS ${WORK}/pkg/app_dispatch)
    message(FATAL_ERROR "packaging: find_package(s3gaze) gave no s3gaze::dispatch on x86-64")
  endif()
  execute_process(COMMAND ${WORK}/pkg/app_dispatch RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "packaging: app_dispatch failed (${rc}):\n${out}\n${err}")
  endif()
  string(STRIP "${out}" out)
  message(STATUS "${out}")
endif()
# 3. add_subdirectory
run(${CMAKE_COMMAND} -S ${SRC}/tests/consumer -B ${WORK}/sub -G ${GENERATOR}
    -DS3GAZE_CONSUME=subdir -DS3GAZE_SRC=${SRC})
run(${CMAKE_COMMAND} --build ${WORK}/sub)
run(${WORK}/sub/app)
message(STATUS "consumer project built and ran through find_package and add_subdirectory")
