#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <thread>
#include <vector>

namespace tsfsl {

void firstTouchInParallel(void* data, std::size_t bytes) {
    constexpr std::size_t kPage = 4096, kMinBytes = std::size_t{64} << 20;
    if (data == nullptr || bytes < kMinBytes) return;
    const std::size_t threads = std::min<std::size_t>(std::thread::hardware_concurrency(), 16);
    if (threads < 2) return;
    // volatile: stores into memory nothing has read yet must still be made
    auto* const base = static_cast<volatile unsigned char*>(data);
    const std::size_t pages = (bytes + kPage - 1) / kPage;
    // contiguous shares: each thread's pages lie in whole huge pages but for the ends
    const auto touch = [&](std::size_t t) {
        const std::size_t first = pages * t / threads, last = pages * (t + 1) / threads;
        for (std::size_t p = first; p < last; ++p)
            base[std::min(p * kPage, bytes - 1)] = 0;
    };
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (std::size_t t = 1; t < threads; ++t)
        pool.emplace_back(touch, t);
    touch(0);
    for (std::thread& th : pool)
        th.join();
}

} // namespace tsfsl
