#include "cli/Memory.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::size_t> failedBytes{0};
}

namespace relievo::cli {
std::size_t lastFailedAllocation() { return failedBytes.load(); }
}  // namespace relievo::cli

// Under AddressSanitizer the sanitizer's own allocator must pair every new with its delete:
// no replacement there (an exhausted allocation aborts with ASan's report instead).
#if !defined(__SANITIZE_ADDRESS__)
// The replaceable global allocation function ([new.delete.single]), as the standard library's
// own: malloc, the new-handler loop, std::bad_alloc. The array and nothrow forms call this one;
// the default operator delete (free) matches it.
void* operator new(std::size_t bytes) {
    if (bytes == 0) bytes = 1;
    for (;;) {
        if (void* p = std::malloc(bytes)) return p;
        std::new_handler handler = std::get_new_handler();
        if (!handler) {
            failedBytes.store(bytes);
            throw std::bad_alloc();
        }
        handler();
    }
}
#endif  // !__SANITIZE_ADDRESS__
