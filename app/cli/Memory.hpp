#pragma once
// relievo-cli's out-of-memory report: the program replaces the global operator new (Memory.cpp)
// only to remember how large the allocation was that failed, so main can say how much memory
// a step needed instead of a bare "std::bad_alloc".
#include <cstddef>

namespace relievo::cli {

// Bytes of the last allocation that failed in this process (0: none).
std::size_t lastFailedAllocation();

}  // namespace relievo::cli
