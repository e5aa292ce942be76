// adviseHugePages, reserveHugePages: room for a big array, backed by transparent huge pages where
// the system has them, and faulted in by several threads. The mesh arrays of a large case run to
// hundreds of MB; taking them in 2 MiB pages cuts the page faults ~500-fold (each a trap into the
// kernel, and a costly one on virtual machines) and the TLB misses of the random accesses that
// face and cell loops make. Only advice and timing: ignored where unsupported, and the results
// never depend on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>
#if __has_include(<sys/mman.h>)
#include <sys/mman.h>
#endif

namespace tsfsl {

// Asks for huge pages under the whole 2 MiB pages of [data, data + bytes), memory not touched yet
// (its first touch is when the kernel picks the page size). Below 8 MiB it does nothing.
inline void adviseHugePages([[maybe_unused]] void* data, [[maybe_unused]] std::size_t bytes) {
#if defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
    if (bytes < 4 * kHuge) return;
    const auto b = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t lo = (b + kHuge - 1) & ~(kHuge - 1), hi = (b + bytes) & ~(kHuge - 1);
    if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
}

// Touches one byte of each page of [data, data + bytes), memory not in use yet, from several
// threads at once. The first touch of a page is its page fault: the kernel zeroes the page and,
// on a virtual machine, the host may first have to back it, which costs more than the zeroing
// (about 0.7 s per GB here on memory the host has not backed). Filling a big vector takes those
// faults one at a time on one thread; taken in parallel first, they cost a fraction of that.
// Below 64 MiB, or on one hardware thread, it does nothing.
void firstTouchInParallel(void* data, std::size_t bytes);

// Room for n elements of `v`, in huge pages where the system has them, its pages already faulted
// in (firstTouchInParallel) so that filling it on one thread runs at memory speed.
template <class T> void reserveHugePages(std::vector<T>& v, std::size_t n) {
    v.reserve(n);
    adviseHugePages(v.data(), v.capacity() * sizeof(T));
    // only the part past the elements: reserve keeps what `v` holds
    firstTouchInParallel(v.data() + v.size(), (v.capacity() - v.size()) * sizeof(T));
}

// A vector of n copies of `value`, in huge pages where the system has them (reserveHugePages).
template <class T> std::vector<T> hugeVector(std::size_t n, const T& value = T{}) {
    std::vector<T> v;
    reserveHugePages(v, n);
    v.assign(n, value);
    return v;
}

} // namespace tsfsl
