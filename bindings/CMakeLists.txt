# SPDX-License-Identifier: MIT
# bindings/: the C API (shared library) and the bindings over it (Python, C#, Blender).
# Each binding's test runs when its tool is on this machine (python3 + numpy + pytest, mono's
# mcs, blender, mingw-w64 + wine); a missing tool skips that test with a configure message.
enable_language(C)
enable_testing()
add_subdirectory(c)
if(NOT CMAKE_CROSSCOMPILING)
  include(${CMAKE_CURRENT_SOURCE_DIR}/python/tests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/csharp/tests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/blender/tests.cmake)
endif()
