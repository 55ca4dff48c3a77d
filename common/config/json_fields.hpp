#pragma once

#include "common/config/config_error.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <initializer_list>
#include <stdexcept>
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
    /// A string without NUL bytes (a path or name with one would be cut short where the OS reads
    /// it, silently naming another file).
    std::string string(std::string_view key) const;
    double number(std::string_view key) const;
    /// An integer within long long (a larger unsigned one is refused, never wrapped).
    long long integer(std::string_view key) const;
    /// An integer in min..max, refused naming the key and the range otherwise.
    long long integer(std::string_view key, long long min, long long max) const;
    /// An integer within int's range, for an int field whose real range validate() checks (with
    /// the flag's name), so that 2^32 + 7 is not read as 7.
    int int_integer(std::string_view key) const;
    bool boolean(std::string_view key) const;

private:
    [[noreturn]] void fail(std::string_view key, std::string_view expected) const;
    const nlohmann::json& object_;
    std::string where_;
};

/// Limits of parse_json_unique_keys: configs and key files are flat objects, so nesting deeper
/// than this is an attack or an accident, and is refused before it costs anything.
inline constexpr std::size_t kMaxJsonDepth = 32;

/// An object with two equal keys (nlohmann would keep the last one, silently), or nesting deeper
/// than kMaxJsonDepth. what() is the message without a source; `key` the repeated key.
struct JsonStructureError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Parses JSON text (nlohmann's strict parser: UTF-8 checked, no comments, no trailing
/// commas) refusing repeated keys and deep nesting. Throws JsonStructureError, or
/// nlohmann::json::exception for text that is not JSON (parse_error, and out_of_range for a
/// number beyond a double such as 1e400). Never quotes the text in its own messages.
nlohmann::json parse_json_unique_keys(std::string_view text);

/// Parses config text: any failure is a ConfigError naming `where` and what is wrong (the byte
/// offset of a syntax error, the repeated key, a number out of range, too deep).
nlohmann::json parse_json_config(std::string_view text, const std::string& where);

/// `text` quoted for an error message: at most `max_chars` characters (then "..."), and bytes
/// outside printable ASCII as \xNN, so a hostile key or value can neither flood the terminal
/// nor drive it.
std::string message_excerpt(std::string_view text, std::size_t max_chars = 64);

}  // namespace reckon
