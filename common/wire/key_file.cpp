#include "common/wire/key_file.hpp"

#include "common/config/json_fields.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>

namespace reckon::wire {
namespace {

constexpr std::string_view kFormat = "reckon-node-key";

int hex_digit(char c) noexcept {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

}  // namespace

std::string key_to_hex(const AesKey& key) {
    static constexpr char digits[] = "0123456789abcdef";
    std::string s;
    for (std::uint8_t b : key) {
        s.push_back(digits[b >> 4]);
        s.push_back(digits[b & 15]);
    }
    return s;
}

std::optional<AesKey> key_from_hex(std::string_view hex) noexcept {
    if (hex.size() != 32) return std::nullopt;
    AesKey k{};
    for (std::size_t i = 0; i < 16; ++i) {
        const int hi = hex_digit(hex[2 * i]), lo = hex_digit(hex[2 * i + 1]);
        if (hi < 0 || lo < 0) return std::nullopt;
        k[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    return k;
}

NodeKey parse_key_file(std::string_view text) {
    nlohmann::json j;
    try {
        j = parse_json_unique_keys(text);
    } catch (const nlohmann::json::exception&) {
        // Not JSON, or a number beyond a double (1e400: out_of_range). The parser's own message
        // may quote key bytes, so it is not passed on.
        throw KeyFileError("key file is not JSON");
    } catch (const JsonStructureError& e) {
        throw KeyFileError(std::string("key file: ") + e.what());  // a repeated field, or nesting
    }
    if (!j.is_object()) throw KeyFileError("key file must be a JSON object");
    for (const auto& [name, value] : j.items()) {
        if (name != "format" && name != "node_id" && name != "key")
            throw KeyFileError("key file: unknown field \"" + message_excerpt(name) + "\" (expected format, node_id, key)");
    }
    if (!j.contains("format") || !j["format"].is_string() || j["format"].get<std::string>() != kFormat)
        throw KeyFileError("key file: \"format\" must be \"reckon-node-key\"");
    if (!j.contains("node_id") || !j["node_id"].is_number_integer())
        throw KeyFileError("key file: \"node_id\" must be an integer 1..65535");
    const auto id = j["node_id"].get<std::int64_t>();
    if (id < 1 || id > 65535) throw KeyFileError("key file: node_id " + std::to_string(id) + " outside 1..65535");
    if (!j.contains("key") || !j["key"].is_string()) throw KeyFileError("key file: \"key\" must be a string of 32 hex digits");
    const std::string hex = j["key"].get<std::string>();
    const auto key = key_from_hex(hex);
    if (!key) {
        throw KeyFileError("key file: \"key\" must be 32 hex digits (16 bytes), got " + std::to_string(hex.size()) +
                           (hex.size() == 32 ? " characters that are not all hex digits" : " characters"));
    }
    if (std::all_of(key->begin(), key->end(), [](std::uint8_t b) { return b == 0; }))
        throw KeyFileError("key file: the key is all zeros, not a generated key");
    return {static_cast<std::uint16_t>(id), *key};
}

std::string format_key_file(const NodeKey& k) {
    nlohmann::ordered_json j;
    j["format"] = kFormat;
    j["node_id"] = k.node_id;
    j["key"] = key_to_hex(k.key);
    return j.dump() + "\n";
}

std::optional<std::string> key_file_permission_problem(std::filesystem::perms p) {
    using std::filesystem::perms;
    const perms others = perms::group_all | perms::others_all;
    if ((p & others) != perms::none) {
        char mode[8];
        std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(p & perms::mask));
        return "mode " + std::string(mode) + " lets group or others at the key; chmod 600 it";
    }
    if ((p & perms::owner_read) == perms::none) return "the owner cannot read it";
    return std::nullopt;
}

}  // namespace reckon::wire
