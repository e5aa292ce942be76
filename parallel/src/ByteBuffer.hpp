// Plain data in and out of the byte buffers that ranks send each other. Only trivially copyable
// values; a reader that runs past its buffer throws (a message cut short is a bug, not a crash).
#pragma once

#include <cstddef>
#include <cstring>
#include <span>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace tsfsl::parallel::detail {

using Bytes = std::vector<std::byte>;

template <class T> void put(Bytes& b, const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t at = b.size();
    b.resize(at + sizeof(T));
    std::memcpy(b.data() + at, &v, sizeof(T));
}

// The count, then the items.
template <class T> void putSpan(Bytes& b, std::span<const T> v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(b, v.size());
    const std::size_t at = b.size();
    b.resize(at + v.size_bytes());
    if (!v.empty()) std::memcpy(b.data() + at, v.data(), v.size_bytes());
}

class ByteReader {
public:
    explicit ByteReader(std::span<const std::byte> b) : b_(b) {}
    template <class T> T get() {
        static_assert(std::is_trivially_copyable_v<T>);
        need(sizeof(T));
        T v;
        std::memcpy(&v, b_.data() + at_, sizeof(T));
        at_ += sizeof(T);
        return v;
    }
    template <class T> std::vector<T> getVector() {
        const auto n = get<std::uint64_t>();
        if (n > (b_.size() - at_) / sizeof(T)) throw std::runtime_error("message cut short");
        std::vector<T> v(n);
        if (n) std::memcpy(v.data(), b_.data() + at_, n * sizeof(T));
        at_ += n * sizeof(T);
        return v;
    }
    [[nodiscard]] bool done() const { return at_ == b_.size(); }

private:
    void need(std::size_t n) const {
        if (b_.size() - at_ < n) throw std::runtime_error("message cut short");
    }
    std::span<const std::byte> b_;
    std::size_t at_ = 0;
};

} // namespace tsfsl::parallel::detail
