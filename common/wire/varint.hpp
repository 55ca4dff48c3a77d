#pragma once
// LEB128 varints (7 data bits per byte, low group first, high bit = "more follows") and zigzag
// mapping of signed values, so that small magnitudes of either sign take one byte. Used by the
// v1 frames (docs/wire-format.md), where every byte costs air time.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace reckon::wire {

inline constexpr std::uint64_t zigzag_encode(std::int64_t v) noexcept {
    return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63);
}
inline constexpr std::int64_t zigzag_decode(std::uint64_t u) noexcept {
    return static_cast<std::int64_t>(u >> 1) ^ -static_cast<std::int64_t>(u & 1);
}

/// Bytes the varint of `v` takes.
inline constexpr std::size_t varint_size(std::uint64_t v) noexcept {
    std::size_t n = 1;
    while (v >= 0x80) {
        v >>= 7;
        ++n;
    }
    return n;
}

inline void put_varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
    while (v >= 0x80) {
        out.push_back(static_cast<std::uint8_t>(v | 0x80));
        v >>= 7;
    }
    out.push_back(static_cast<std::uint8_t>(v));
}
inline void put_svarint(std::vector<std::uint8_t>& out, std::int64_t v) { put_varint(out, zigzag_encode(v)); }

/// Bounds-checked reader over a payload: every read returns std::nullopt instead of running past
/// the end, and a varint longer than `max_bytes` or with a redundant (zero) last group is refused,
/// so each value has exactly one encoding (a decoded frame re-encodes to the same bytes).
class VarReader {
public:
    explicit VarReader(std::span<const std::uint8_t> in) noexcept : in_(in) {}
    bool at_end() const noexcept { return pos_ >= in_.size(); }
    std::size_t remaining() const noexcept { return in_.size() - pos_; }

    std::optional<std::uint8_t> u8() noexcept {
        if (at_end()) return std::nullopt;
        return in_[pos_++];
    }
    std::optional<std::uint16_t> u16() noexcept {
        if (remaining() < 2) return std::nullopt;
        const auto v = static_cast<std::uint16_t>(in_[pos_] | (in_[pos_ + 1] << 8));
        pos_ += 2;
        return v;
    }
    std::optional<std::uint64_t> varint(std::size_t max_bytes = 5) noexcept {
        std::uint64_t v = 0;
        for (std::size_t i = 0; i < max_bytes; ++i) {
            if (at_end()) return std::nullopt;
            const std::uint8_t b = in_[pos_++];
            v |= static_cast<std::uint64_t>(b & 0x7F) << (7 * i);
            if ((b & 0x80) == 0) {
                if (i > 0 && b == 0) return std::nullopt;  // non-minimal encoding
                return v;
            }
        }
        return std::nullopt;
    }
    std::optional<std::int64_t> svarint(std::size_t max_bytes = 5) noexcept {
        const auto u = varint(max_bytes);
        if (!u) return std::nullopt;
        return zigzag_decode(*u);
    }

private:
    std::span<const std::uint8_t> in_;
    std::size_t pos_ = 0;
};

}  // namespace reckon::wire
