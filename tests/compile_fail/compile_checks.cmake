# SPDX-License-Identifier: MIT
# Compile-only checks of the configuration contract (pipeline/contract.hpp), with the build's
# compiler and with Clang when it is installed: fail_*.cpp must not compile and must give the
# message their "// expect" lines name; ok_*.cpp must compile. Label compile_fail; every check
# is one -fsyntax-only compile, so they run in the release stage only (scripts/test.sh).
set(_cf_dir ${CMAKE_CURRENT_LIST_DIR})
set(_cf_includes "$<JOIN:$<TARGET_PROPERTY:s3gaze,INTERFACE_INCLUDE_DIRECTORIES>,|>")
set(_cf_compilers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND _cf_compilers "gcc=${CMAKE_CXX_COMPILER}")
elseif(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  list(APPEND _cf_compilers "clang=${CMAKE_CXX_COMPILER}")
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  find_program(S3GAZE_CLANGXX NAMES clang++ clang++-14)
  if(S3GAZE_CLANGXX)
    list(APPEND _cf_compilers "clang=${S3GAZE_CLANGXX}")
  endif()
endif()
file(GLOB _cf_srcs CONFIGURE_DEPENDS ${_cf_dir}/fail_*.cpp ${_cf_dir}/ok_*.cpp)
foreach(pair IN LISTS _cf_compilers)
  string(REPLACE "=" ";" pair "${pair}")
  list(GET pair 0 _kind)
  list(GET pair 1 _cxx)
  foreach(src IN LISTS _cf_srcs)
    get_filename_component(_name ${src} NAME_WE)
    if(_name MATCHES "^ok_")
      set(_mode ok)
    else()
      set(_mode fail)
    endif()
    add_test(NAME "compile_fail: ${_kind}: ${_name}"
      COMMAND ${CMAKE_COMMAND} -DCXX=${_cxx} -DKIND=${_kind} -DSRC=${src} "-DINCLUDES=${_cf_includes}"
              -DMODE=${_mode} -P ${_cf_dir}/run_check.cmake)
    set_tests_properties("compile_fail: ${_kind}: ${_name}" PROPERTIES LABELS compile_fail TIMEOUT 300)
  endforeach()
endforeach()
