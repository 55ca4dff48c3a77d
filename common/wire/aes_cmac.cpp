#include "common/wire/aes_cmac.hpp"

#include <openssl/core_names.h>
#include <openssl/evp.h>
#include <openssl/params.h>

#include <memory>
#include <stdexcept>

namespace reckon::wire {
namespace {

struct MacDeleter {
    void operator()(EVP_MAC* m) const noexcept { EVP_MAC_free(m); }
};
struct CtxDeleter {
    void operator()(EVP_MAC_CTX* c) const noexcept { EVP_MAC_CTX_free(c); }
};

}  // namespace

CmacTag aes128_cmac(const AesKey& key, std::span<const std::uint8_t> message) {
    // Fetched per call: no global state in common/, and a frame is a few dozen bytes a second.
    const std::unique_ptr<EVP_MAC, MacDeleter> mac(EVP_MAC_fetch(nullptr, "CMAC", nullptr));
    if (!mac) throw std::runtime_error("libcrypto: CMAC is not available");
    const std::unique_ptr<EVP_MAC_CTX, CtxDeleter> ctx(EVP_MAC_CTX_new(mac.get()));
    if (!ctx) throw std::runtime_error("libcrypto: cannot create a CMAC context");
    char cipher[] = "AES-128-CBC";
    const OSSL_PARAM params[] = {
        OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_CIPHER, cipher, 0),
        OSSL_PARAM_construct_end(),
    };
    if (EVP_MAC_init(ctx.get(), key.data(), key.size(), params) != 1)
        throw std::runtime_error("libcrypto: CMAC init with AES-128-CBC failed");
    if (!message.empty() && EVP_MAC_update(ctx.get(), message.data(), message.size()) != 1)
        throw std::runtime_error("libcrypto: CMAC update failed");
    CmacTag tag{};
    std::size_t len = 0;
    if (EVP_MAC_final(ctx.get(), tag.data(), &len, tag.size()) != 1 || len != tag.size())
        throw std::runtime_error("libcrypto: CMAC final failed");
    return tag;
}

}  // namespace reckon::wire
