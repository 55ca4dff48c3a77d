#pragma once
// Hex helpers and the documented test key (docs/wire-format.md) shared by the v1 tests.
#include "common/wire/aes_cmac.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace reckon::wire::testing {

inline std::vector<std::uint8_t> from_hex(const std::string& h) {
    std::vector<std::uint8_t> v;
    for (std::size_t i = 0; i + 1 < h.size(); i += 2) v.push_back(static_cast<std::uint8_t>(std::stoi(h.substr(i, 2), nullptr, 16)));
    return v;
}

inline std::string to_hex(std::span<const std::uint8_t> v) {
    static const char* d = "0123456789abcdef";
    std::string s;
    for (auto b : v) s += {d[b >> 4], d[b & 15]};
    return s;
}

/// 00 01 02 ... 0f: the key of the documented vectors.
inline AesKey test_key() {
    AesKey k{};
    for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i);
    return k;
}

}  // namespace reckon::wire::testing
