#pragma once
// AES-128-CMAC (RFC 4493, NIST SP 800-38B) through OpenSSL 3's EVP_MAC interface: the v1 frames'
// message integrity code. No cryptography is implemented here, only the call.
#include <array>
#include <cstdint>
#include <span>

namespace reckon::wire {

using AesKey = std::array<std::uint8_t, 16>;
using CmacTag = std::array<std::uint8_t, 16>;

/// The full 16-byte CMAC of `message` under `key`. Throws std::runtime_error if libcrypto
/// fails (no AES-128-CBC in the loaded provider), which a working OpenSSL never does.
CmacTag aes128_cmac(const AesKey& key, std::span<const std::uint8_t> message);

}  // namespace reckon::wire
