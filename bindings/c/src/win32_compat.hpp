// SPDX-License-Identifier: MIT
// win32_compat.hpp: what the io layer needs from POSIX that Windows spells differently.
// Included before any s3gaze io header in the C API's sources. io/file.hpp's atomic write
// calls ::fsync; the Windows CRT's equivalent is _commit (flushes a descriptor to disk).
#pragma once
#if defined(_WIN32)
#include <io.h>
inline int fsync(int fd) { return _commit(fd); }
#endif
