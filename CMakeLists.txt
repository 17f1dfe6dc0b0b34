# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
# The version is written once, in include/s3gaze/version.hpp (semantic versioning; CHANGELOG.md).
file(STRINGS ${CMAKE_CURRENT_LIST_DIR}/include/s3gaze/version.hpp _s3gaze_version_defs
     REGEX "^#define S3GAZE_VERSION_(MAJOR|MINOR|PATCH) +[0-9]+$")
set(_s3gaze_version "")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "S3GAZE_VERSION_${_part} +([0-9]+)" _m "${_s3gaze_version_defs}")
  if(NOT _m)
    message(FATAL_ERROR "include/s3gaze/version.hpp: no '#define S3GAZE_VERSION_${_part} N' line")
  endif()
  list(APPEND _s3gaze_version ${CMAKE_MATCH_1})
endforeach()
list(JOIN _s3gaze_version "." _s3gaze_version)
project(s3gaze VERSION ${_s3gaze_version} LANGUAGES CXX
        DESCRIPTION "Speech, script and scene driven head and eye animation (header-only)")

# Top-level or add_subdirectory()?
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(S3GAZE_IS_TOP ON)
else()
  set(S3GAZE_IS_TOP OFF)
endif()

option(S3GAZE_BUILD_TESTS "Build the unit tests" ${S3GAZE_IS_TOP})
option(S3GAZE_BUILD_EXAMPLES "Build the s3gaze tool and the API examples" ${S3GAZE_IS_TOP})
option(S3GAZE_BUILD_API_EXAMPLES "With S3GAZE_BUILD_EXAMPLES: also the API examples (examples/*.cpp); the asan preset builds the tool only" ON)
option(S3GAZE_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(S3GAZE_BUILD_FUZZ "Build the libFuzzer targets (clang)" OFF)
option(S3GAZE_BUILD_HEADER_CHECK "Compile every public header on its own" ${S3GAZE_IS_TOP})
option(S3GAZE_INSTALL "Generate the install target" ${S3GAZE_IS_TOP})
if(S3GAZE_IS_TOP AND S3GAZE_BUILD_EXAMPLES)
  set(_s3gaze_bindings_default ON)
else()
  set(_s3gaze_bindings_default OFF)
endif()
option(S3GAZE_BUILD_BINDINGS "Build the C API shared library and the bindings' tests (bindings/)" ${_s3gaze_bindings_default})
option(S3GAZE_NATIVE "Compile tests/tools for the build machine's CPU (-march=native)" OFF)
set(S3GAZE_SIMD_FLAGS "" CACHE STRING "Extra SIMD flags for tests, tools and benchmarks (e.g. -mavx2 -mfma)")

if(S3GAZE_CROSS_DEPS)
  # Cross builds (cmake/toolchains/*): the header-only dependencies are the host's Debian
  # packages, exposed through a staging directory that holds only them.
  set(_deps ${CMAKE_BINARY_DIR}/cross-deps)
  file(MAKE_DIRECTORY ${_deps})
  foreach(pair "Eigen=/usr/include/eigen3/Eigen" "xsimd=/usr/include/xsimd"
               "nlohmann=/usr/include/nlohmann" "catch2=/usr/include/catch2")
    string(REPLACE "=" ";" pair "${pair}")
    list(GET pair 0 _name)
    list(GET pair 1 _target)
    if(NOT EXISTS ${_deps}/${_name})
      file(CREATE_LINK ${_target} ${_deps}/${_name} SYMBOLIC)
    endif()
  endforeach()
  foreach(t Eigen3::Eigen xsimd nlohmann_json::nlohmann_json Catch2::Catch2)
    add_library(${t} INTERFACE IMPORTED)
    set_target_properties(${t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_deps})
  endforeach()
  set(nlohmann_json_FOUND ON)
  list(APPEND CMAKE_MODULE_PATH /usr/lib/cmake/Catch2)
else()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(xsimd REQUIRED)
# Debian 12's xsimd 8 exports a link to "xtl" (only needed by its xtensor bridge); give it an
# empty target when xtl is not installed so no bogus -lxtl reaches the linker.
if(NOT TARGET xtl)
  add_library(xtl INTERFACE IMPORTED)
endif()
find_package(nlohmann_json 3.10 QUIET)
endif()

include(GNUInstallDirs)

# ---- core: header-only, no JSON, no files ----------------------------------------------
add_library(s3gaze INTERFACE)
add_library(s3gaze::s3gaze ALIAS s3gaze)
target_compile_features(s3gaze INTERFACE cxx_std_17)
target_include_directories(s3gaze INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/models>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(s3gaze INTERFACE Eigen3::Eigen xsimd)
# Reproducibility: no implicit fused multiply-add, so the same seed gives the same bits on
# x86-64 and ARM (docs/conventions.md, "Determinism").
target_compile_options(s3gaze INTERFACE
  $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>,$<CXX_COMPILER_ID:AppleClang>>:-ffp-contract=off>)

# ---- io: files and JSON ----------------------------------------------------------------
if(nlohmann_json_FOUND)
  add_library(s3gaze_io INTERFACE)
  add_library(s3gaze::io ALIAS s3gaze_io)
  set_target_properties(s3gaze_io PROPERTIES EXPORT_NAME io)
  target_link_libraries(s3gaze_io INTERFACE s3gaze nlohmann_json::nlohmann_json)
  set(S3GAZE_HAS_IO ON)
  # Optional: libsndfile (Debian libsndfile1-dev) lets io/audio_file.hpp read FLAC, MP3, Ogg
  # Vorbis and Opus besides WAV. Found by pkg-config; off with -DS3GAZE_WITH_SNDFILE=OFF.
  option(S3GAZE_WITH_SNDFILE "Read FLAC/MP3/Ogg/Opus audio through libsndfile when it is found" ON)
  if(S3GAZE_WITH_SNDFILE AND NOT CMAKE_CROSSCOMPILING)
    find_package(PkgConfig QUIET)
    if(PkgConfig_FOUND)
      pkg_check_modules(S3GAZE_SNDFILE QUIET IMPORTED_TARGET sndfile>=1.1)
    endif()
    if(S3GAZE_SNDFILE_FOUND)
      target_link_libraries(s3gaze_io INTERFACE PkgConfig::S3GAZE_SNDFILE)
      target_compile_definitions(s3gaze_io INTERFACE S3GAZE_HAS_SNDFILE=1)
      message(STATUS "s3gaze: libsndfile ${S3GAZE_SNDFILE_VERSION}: io reads FLAC, MP3, Ogg Vorbis, Opus")
    else()
      message(STATUS "s3gaze: libsndfile not found; io reads WAV only")
    endif()
  endif()
else()
  set(S3GAZE_HAS_IO OFF)
  message(STATUS "s3gaze: nlohmann_json not found; s3gaze::io, tools and tests disabled")
endif()

# ---- test-only weight headers: tests/support/weights/s3gaze/models/test_*.hpp (generated by
# models/reference/regen_headers.sh); used by the tests and benchmarks, never installed.
add_library(s3gaze_test_weights INTERFACE)
target_include_directories(s3gaze_test_weights INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/tests/support/weights)

# ---- project-internal flags for our own programs ---------------------------------------
add_library(s3gaze_dev_flags INTERFACE)
target_compile_options(s3gaze_dev_flags INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
if(S3GAZE_NATIVE)
  target_compile_options(s3gaze_dev_flags INTERFACE -march=native)
elseif(S3GAZE_SIMD_FLAGS)
  separate_arguments(_simd UNIX_COMMAND "${S3GAZE_SIMD_FLAGS}")
  target_compile_options(s3gaze_dev_flags INTERFACE ${_simd})
endif()

# ---- run-time ISA dispatch (include/s3gaze/net/simd/dispatch.hpp) ---------------------
# s3gaze::dispatch: the net kernels and the front end's FFTs compiled once per x86-64
# instruction set (each in its own namespace), the best one chosen at run time. The project's
# programs use it when they are built for the baseline (neither S3GAZE_NATIVE nor
# S3GAZE_SIMD_FLAGS): what a plain `cmake -DCMAKE_BUILD_TYPE=Release` gives.
set(_s3gaze_dispatch_default OFF)
if(S3GAZE_IS_TOP AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(_s3gaze_dispatch_default ON)
endif()
option(S3GAZE_DISPATCH "Build s3gaze::dispatch (run-time ISA dispatch) and use it for the baseline build's programs" ${_s3gaze_dispatch_default})
if(S3GAZE_DISPATCH)
  add_library(s3gaze_dispatch STATIC src/dispatch/select.cpp)
  add_library(s3gaze::dispatch ALIAS s3gaze_dispatch)
  set_target_properties(s3gaze_dispatch PROPERTIES EXPORT_NAME dispatch)
  target_link_libraries(s3gaze_dispatch PUBLIC s3gaze)
  target_compile_definitions(s3gaze_dispatch INTERFACE S3GAZE_DISPATCH=1)
  # Position-independent: the bindings' shared library (libs3gaze.so) and users' plugins link it.
  set_target_properties(s3gaze_dispatch PROPERTIES POSITION_INDEPENDENT_CODE ON)
  set(_s3gaze_isas
    "sse2="
    "avx2=-mavx2 -mfma -mf16c"
    "avx512=-mavx2 -mfma -mf16c -mavx512f -mavx512cd -mavx512dq -mavx512bw -mavx512vl"
    "avx512bf16=-mavx2 -mfma -mf16c -mavx512f -mavx512cd -mavx512dq -mavx512bw -mavx512vl -mavx512bf16")
  foreach(_pair IN LISTS _s3gaze_isas)
    string(REPLACE "=" ";" _pair "${_pair}")
    list(GET _pair 0 _isa)
    list(LENGTH _pair _n)
    set(_flags "")
    if(_n GREATER 1)
      list(GET _pair 1 _flags)
      separate_arguments(_flags UNIX_COMMAND "${_flags}")
    endif()
    add_library(s3gaze_dispatch_${_isa} OBJECT src/dispatch/isa_table.cpp)
    set_target_properties(s3gaze_dispatch_${_isa} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_link_libraries(s3gaze_dispatch_${_isa} PRIVATE s3gaze)
    target_compile_definitions(s3gaze_dispatch_${_isa} PRIVATE S3GAZE_ISA_NAME=${_isa})
    target_compile_options(s3gaze_dispatch_${_isa} PRIVATE ${_flags})
    target_sources(s3gaze_dispatch PRIVATE $<TARGET_OBJECTS:s3gaze_dispatch_${_isa}>)
  endforeach()
  if(NOT S3GAZE_NATIVE AND NOT S3GAZE_SIMD_FLAGS)
    target_link_libraries(s3gaze_dev_flags INTERFACE s3gaze_dispatch)
    set(S3GAZE_DEV_DISPATCH ON)  # tests/: the per-ISA runs (cmake/dispatch_tests.cmake)
  endif()
endif()

# ---- install / package -----------------------------------------------------------------
if(S3GAZE_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY models/s3gaze/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/s3gaze
          OPTIONAL FILES_MATCHING PATTERN "*.hpp")
  set(_targets s3gaze)
  if(S3GAZE_HAS_IO)
    list(APPEND _targets s3gaze_io)
  endif()
  if(TARGET s3gaze_dispatch)
    # s3gaze::dispatch: the compiled kernel tables (static, position-independent), so that a
    # find_package user's portable build picks the CPU's widest kernels too
    list(APPEND _targets s3gaze_dispatch)
  endif()
  install(TARGETS ${_targets} EXPORT s3gazeTargets)
  install(EXPORT s3gazeTargets NAMESPACE s3gaze:: DESTINATION ${CMAKE_INSTALL_DATADIR}/s3gaze/cmake)
  configure_package_config_file(cmake/s3gazeConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/s3gazeConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/s3gaze/cmake)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/s3gazeConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/s3gazeConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/s3gazeConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_DATADIR}/s3gaze/cmake)
endif()

if(S3GAZE_BUILD_HEADER_CHECK)
  include(cmake/header_check.cmake)
endif()
if((S3GAZE_BUILD_EXAMPLES OR S3GAZE_BUILD_TESTS) AND S3GAZE_HAS_IO)
  include(cmake/viewer_page.cmake)  # the viewer page, embedded into the tool (no node needed)
endif()
if(S3GAZE_BUILD_EXAMPLES AND S3GAZE_HAS_IO)
  add_subdirectory(examples)
endif()
# The training kit (teachers, generators, realism statistics, s3gaze-train): never installed.
add_subdirectory(training)
if(S3GAZE_BUILD_TESTS AND S3GAZE_HAS_IO)
  enable_testing()
  add_subdirectory(tests)
endif()
if(S3GAZE_BUILD_BINDINGS AND S3GAZE_HAS_IO AND (NOT CMAKE_CROSSCOMPILING OR WIN32))
  add_subdirectory(bindings)
endif()
if(S3GAZE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(S3GAZE_BUILD_FUZZ AND S3GAZE_HAS_IO)
  add_subdirectory(tests/fuzz)
endif()
