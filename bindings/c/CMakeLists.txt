# SPDX-License-Identifier: MIT
# The C API: one shared library, libs3gaze.so / s3gaze.dll / libs3gaze.dylib, exporting only the
# S3GAZE_API functions of include/s3gaze.h (everything else hidden).
add_library(s3gaze_capi SHARED src/s3gaze_capi.cpp)
add_library(s3gaze::capi ALIAS s3gaze_capi)
target_include_directories(s3gaze_capi PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The core's asserts call a handler inside the library (see s3gaze_capi.cpp).
target_compile_definitions(s3gaze_capi PRIVATE S3GAZE_BUILDING_CAPI S3GAZE_ASSERT_MODE=3)
# Same flags as the tool (s3gaze_dev_flags: SIMD level), so the frames are the tool's bit for bit.
target_link_libraries(s3gaze_capi PRIVATE s3gaze::io s3gaze_dev_flags)
set_target_properties(s3gaze_capi PROPERTIES
  OUTPUT_NAME s3gaze
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
  ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
if(WIN32)
  # s3gaze.dll (no "lib" prefix), self-contained: the GCC runtime linked in statically.
  set_target_properties(s3gaze_capi PROPERTIES PREFIX "" IMPORT_PREFIX "")
  if(MINGW)
    target_link_options(s3gaze_capi PRIVATE -static-libgcc -static-libstdc++ -static)
  endif()
elseif(APPLE)
  set_target_properties(s3gaze_capi PROPERTIES INSTALL_NAME_DIR "@rpath")
else()
  # Only s3gaze_* leaves the library (also the libstdc++ template instances the headers would
  # otherwise export as weak symbols).
  target_link_options(s3gaze_capi PRIVATE -Wl,--no-undefined -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/exports.map)
  set_target_properties(s3gaze_capi PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/exports.map)
endif()
if(S3GAZE_INSTALL)
  install(TARGETS s3gaze_capi LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES include/s3gaze.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()

# ---- tests ----------------------------------------------------------------------------------
set(_demo ${PROJECT_SOURCE_DIR}/examples/data/demo)
# The C program: strict C99.
add_executable(capi_test_c tests/capi_test.c)
target_link_libraries(capi_test_c PRIVATE s3gaze_capi $<$<NOT:$<C_COMPILER_ID:MSVC>>:m>)
set_target_properties(capi_test_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(capi_test_c PRIVATE -std=c99 -Wall -Wextra -Werror -pedantic)
endif()
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=([a-z,]+)")
  # the asan preset sets sanitizers for C++ compiling and executables only: the C test and the
  # shared library's link get the same
  target_compile_options(capi_test_c PRIVATE -fsanitize=${CMAKE_MATCH_1} -fno-omit-frame-pointer)
  target_link_options(s3gaze_capi PRIVATE -fsanitize=${CMAKE_MATCH_1})
endif()

# The C++ reference: the same scene through pipeline::pipeline<> directly.
add_executable(capi_reference tests/reference.cpp)
target_link_libraries(capi_reference PRIVATE s3gaze::io s3gaze_dev_flags)
target_include_directories(capi_reference PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(capi_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

set(_w ${CMAKE_CURRENT_BINARY_DIR}/work)
file(MAKE_DIRECTORY ${_w})
add_test(NAME "bindings: c reference frames (C++ pipeline)"
  COMMAND capi_reference ${_demo}/scene.json 7 30 ${_w}/reference_7.bin)
set_tests_properties("bindings: c reference frames (C++ pipeline)" PROPERTIES FIXTURES_SETUP capi_ref LABELS bindings)
add_test(NAME "bindings: c reference frames without face scanning (C++ pipeline)"
  COMMAND capi_reference ${_demo}/scene.json 7 30 ${_w}/reference_7_noscan.bin --no-face-scan)
set_tests_properties("bindings: c reference frames without face scanning (C++ pipeline)" PROPERTIES
  FIXTURES_SETUP capi_ref LABELS bindings)
add_test(NAME "bindings: c api offline, streamed, errors (C99 program)"
  COMMAND capi_test_c ${_demo}/scene.json ${_w}/reference_7.bin ${_w} ${_w}/reference_7_noscan.bin)
set_tests_properties("bindings: c api offline, streamed, errors (C99 program)" PROPERTIES
  FIXTURES_REQUIRED capi_ref FIXTURES_SETUP capi_json LABELS bindings TIMEOUT 600)
if(TARGET s3gaze_tool AND NOT CMAKE_CROSSCOMPILING)
  # The C API's JSON export equals the tool's output for the same scene and seed, byte for byte.
  add_test(NAME "bindings: c tool json"
    COMMAND s3gaze_tool animate ${_demo}/scene.json -o ${_w}/tool_7.json --seed 7 --fps 30)
  set_tests_properties("bindings: c tool json" PROPERTIES FIXTURES_SETUP capi_tool LABELS bindings)
  add_test(NAME "bindings: c export equals the tool's json"
    COMMAND ${CMAKE_COMMAND} -E compare_files ${_w}/capi_7.json ${_w}/tool_7.json)
  set_tests_properties("bindings: c export equals the tool's json" PROPERTIES
    FIXTURES_REQUIRED "capi_json;capi_tool" LABELS bindings)
  # s3gaze_options.face_scan = 0 is the tool's --no-face-scan.
  add_test(NAME "bindings: c tool json --no-face-scan"
    COMMAND s3gaze_tool animate ${_demo}/scene.json -o ${_w}/tool_7_noscan.json --seed 7 --fps 30 --no-face-scan)
  set_tests_properties("bindings: c tool json --no-face-scan" PROPERTIES FIXTURES_SETUP capi_tool LABELS bindings)
  add_test(NAME "bindings: c export with face_scan 0 equals the tool's --no-face-scan json"
    COMMAND ${CMAKE_COMMAND} -E compare_files ${_w}/capi_7_noscan.json ${_w}/tool_7_noscan.json)
  set_tests_properties("bindings: c export with face_scan 0 equals the tool's --no-face-scan json" PROPERTIES
    FIXTURES_REQUIRED "capi_json;capi_tool" LABELS bindings)
endif()

# The README's C example, compiled as C99 and run on the demo (native builds).
if(NOT CMAKE_CROSSCOMPILING)
add_test(NAME "bindings: c readme example"
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DHEADING=C -DFENCE=c -DSRC=${PROJECT_SOURCE_DIR}
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/readme -DCC=${CMAKE_C_COMPILER} -DINCLUDE=${CMAKE_CURRENT_SOURCE_DIR}/include
          -DLIBDIR=$<TARGET_FILE_DIR:s3gaze_capi> -P ${PROJECT_SOURCE_DIR}/bindings/readme_example.cmake)
set_tests_properties("bindings: c readme example" PROPERTIES LABELS bindings)
endif()

# Real-time rules: no allocation (counting malloc) and no system call (seccomp strict) in
# push/pull/finish. Interposes malloc, so not under ASan (the asan stage excludes it).
if(CMAKE_SYSTEM_NAME STREQUAL "Linux" AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_executable(capi_realtime_test tests/realtime.cpp)
  target_link_libraries(capi_realtime_test PRIVATE s3gaze_capi)
  set_target_properties(capi_realtime_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  add_test(NAME "bindings: c realtime push/pull allocate nothing, no syscalls"
    COMMAND capi_realtime_test ${_demo}/scene.json)
  set_tests_properties("bindings: c realtime push/pull allocate nothing, no syscalls" PROPERTIES LABELS bindings)
  # Exported symbols: only s3gaze_* (visibility=hidden for the rest).
  add_test(NAME "bindings: c exports only s3gaze_ symbols"
    COMMAND ${CMAKE_COMMAND} -DLIB=$<TARGET_FILE:s3gaze_capi> -DNM=${CMAKE_NM} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_exports.cmake)
  set_tests_properties("bindings: c exports only s3gaze_ symbols" PROPERTIES LABELS bindings)
endif()

# Windows: the library and the C test cross-built with mingw-w64, run under wine.
if(NOT CMAKE_CROSSCOMPILING)
  include(${CMAKE_CURRENT_SOURCE_DIR}/tests/windows.cmake)
endif()
