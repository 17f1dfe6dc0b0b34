# SPDX-License-Identifier: MIT
# tests/embedded/qemu_compare.cmake: builds the Cortex-M7 image (scripts/build-embedded.sh),
# runs it under qemu-system-arm (mps2-an500, -icount shift=0, semihosting) on the two dialogue
# tracks of tests/data/audio and compares its frames with the host build of the same
# configuration (host_reference check). Variables: SRC (source tree), WORK (scratch dir),
# HOST (host_reference), QEMU (qemu-system-arm), SECONDS (clip length).
foreach(v SRC WORK HOST QEMU SECONDS)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "qemu_compare.cmake: -D${v}= is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK}/run)
file(MAKE_DIRECTORY ${WORK}/run)

execute_process(COMMAND bash ${SRC}/scripts/build-embedded.sh ${WORK}/cm7
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "build-embedded.sh failed (${rc}):\n${out}\n${err}")
endif()
string(REGEX MATCH "mps2-an500 image[^\n]*" sizes "${out}")
message(STATUS "${sizes}")

execute_process(COMMAND ${HOST} input ${SRC}/tests/data/audio/dialogue_speakerA.wav
                        ${SRC}/tests/data/audio/dialogue_speakerB.wav ${SECONDS} ${WORK}/run/s3gaze_in.raw
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "host_reference input failed (${rc})")
endif()

# The image reads and writes its files in qemu's working directory. -icount shift=0: one
# instruction = 1 ns of virtual time (the SysTick timing). A hang (hard fault loop) times out.
execute_process(COMMAND ${QEMU} -M mps2-an500 -nographic -monitor none -serial none
                        -semihosting-config enable=on,target=native -icount shift=0
                        -kernel ${WORK}/cm7/s3gaze_mps2_an500.elf
  WORKING_DIRECTORY ${WORK}/run RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
# Semihosting console text arrives on qemu's stderr.
message(STATUS "image console:\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "qemu run failed (${rc}):\n${out}\n${err}")
endif()

execute_process(COMMAND ${HOST} check ${WORK}/run/s3gaze_in.raw ${WORK}/run/s3gaze_out.bin ${WORK}/run/s3gaze_timing.bin
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "host_reference check failed (${rc})")
endif()
