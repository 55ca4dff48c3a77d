#pragma once
// A node key file (docs/wire-format.md, "Key files"):
//   {"format": "reckon-node-key", "node_id": 7, "key": "000102030405060708090a0b0c0d0e0f"}
// Pure parse and format; reading the file and checking its permissions is the caller's I/O, with
// key_file_permission_problem() deciding what is acceptable.
#include "common/wire/aes_cmac.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace reckon::wire {

struct NodeKey {
    std::uint16_t node_id = 0;
    AesKey key{};
};

/// A key file that is not valid; what() says which field and why, never the key itself.
struct KeyFileError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Throws KeyFileError: not JSON, not an object, "format" missing or not "reckon-node-key",
/// node_id not an integer in 1..65535, key not exactly 32 hex digits or all zero, unknown field.
NodeKey parse_key_file(std::string_view text);

/// The file text (one JSON object and a newline) that parse_key_file reads back.
std::string format_key_file(const NodeKey& k);

std::string key_to_hex(const AesKey& key);  ///< 32 lower-case hex digits
std::optional<AesKey> key_from_hex(std::string_view hex) noexcept;

/// Why a key file with these permission bits must not be trusted (group or others may read or
/// write it), or std::nullopt when it is owner-only (0600 or 0400).
std::optional<std::string> key_file_permission_problem(std::filesystem::perms p);

}  // namespace reckon::wire
