#pragma once

#include "common/config/config_error.hpp"

#include <nlohmann/json.hpp>

#include <initializer_list>
#include <string>
#include <span>
#include <string_view>

namespace reckon {

/// Typed reads of a JSON config object that fail with a message naming the key, so that a
/// typo in a config file is reported, never silently ignored.
class JsonFields {
public:
    /// `where` names the source in messages, e.g. "config file node.json".
    JsonFields(const nlohmann::json& object, std::string where);

    /// Rejects keys outside `known`.
    void allow_only(std::initializer_list<std::string_view> known) const;
    /// The same over two lists: a binary's own keys and a shared group (e.g. kLoraKeys).
    void allow_only(std::initializer_list<std::string_view> known, std::span<const std::string_view> more) const;

    bool has(std::string_view key) const { return object_.contains(std::string(key)); }
    std::string string(std::string_view key) const;
    double number(std::string_view key) const;
    long long integer(std::string_view key) const;
    bool boolean(std::string_view key) const;

private:
    [[noreturn]] void fail(std::string_view key, std::string_view expected) const;
    const nlohmann::json& object_;
    std::string where_;
};

/// Parses config text; a syntax error is a ConfigError naming `where` and the byte offset.
nlohmann::json parse_json_config(std::string_view text, const std::string& where);

}  // namespace reckon
