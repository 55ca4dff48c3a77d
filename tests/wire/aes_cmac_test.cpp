// The RFC 4493 section 4 test vectors (AES-128 key 2b7e1516..., messages of 0, 16, 40, 64 bytes)
// through the libcrypto wrapper the v1 MIC uses.
#include "common/wire/aes_cmac.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace reckon::wire {
namespace {

std::vector<std::uint8_t> from_hex(const std::string& h) {
    std::vector<std::uint8_t> v;
    for (std::size_t i = 0; i + 1 < h.size(); i += 2) v.push_back(static_cast<std::uint8_t>(std::stoi(h.substr(i, 2), nullptr, 16)));
    return v;
}

std::string to_hex(const CmacTag& t) {
    static const char* d = "0123456789abcdef";
    std::string s;
    for (auto b : t) s += {d[b >> 4], d[b & 15]};
    return s;
}

const AesKey kRfcKey = [] {
    AesKey k{};
    const auto v = from_hex("2b7e151628aed2a6abf7158809cf4f3c");
    std::copy(v.begin(), v.end(), k.begin());
    return k;
}();

const std::string kMessage =
    "6bc1bee22e409f96e93d7e117393172aae2d8a571e03ac9c9eb76fac45af8e5130c81c46a35ce411e5fbc1191a0a52eff69f2445df4f9b17ad2b417be66c3710";

TEST(AesCmac, Rfc4493EmptyMessage) {
    EXPECT_EQ(to_hex(aes128_cmac(kRfcKey, {})), "bb1d6929e95937287fa37d129b756746");
}

TEST(AesCmac, Rfc4493OneBlock) {
    EXPECT_EQ(to_hex(aes128_cmac(kRfcKey, from_hex(kMessage.substr(0, 32)))), "070a16b46b4d4144f79bdd9dd04a287c");
}

TEST(AesCmac, Rfc4493PartialLastBlock) {
    EXPECT_EQ(to_hex(aes128_cmac(kRfcKey, from_hex(kMessage.substr(0, 80)))), "dfa66747de9ae63030ca32611497c827");
}

TEST(AesCmac, Rfc4493FourBlocks) {
    EXPECT_EQ(to_hex(aes128_cmac(kRfcKey, from_hex(kMessage))), "51f0bebf7e3b9d92fc49741779363cfe");
}

TEST(AesCmac, DependsOnTheKey) {
    AesKey other = kRfcKey;
    other[15] ^= 1;
    EXPECT_NE(aes128_cmac(other, from_hex(kMessage)), aes128_cmac(kRfcKey, from_hex(kMessage)));
}

}  // namespace
}  // namespace reckon::wire
