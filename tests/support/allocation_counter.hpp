// Counts every heap request of the executable it is linked into: allocation_counter.cpp defines
// __wrap_malloc/calloc/realloc, and the executable links with
// -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc (tests/CMakeLists.txt), so its own code, Eigen and
// CppUTest's operator new are all seen.
#pragma once

namespace sixdof::test {

/// Heap requests (malloc, calloc, realloc) since the program started.
long allocations();

}  // namespace sixdof::test
