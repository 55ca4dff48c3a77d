#include "common/config/json_fields.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <vector>

namespace reckon {

JsonFields::JsonFields(const nlohmann::json& object, std::string where)
    : object_(object), where_(std::move(where)) {
    if (!object_.is_object()) throw ConfigError(where_ + ": expected a JSON object");
}

void JsonFields::allow_only(std::initializer_list<std::string_view> known) const { allow_only(known, {}); }

void JsonFields::allow_only(std::initializer_list<std::string_view> known, std::span<const std::string_view> more) const {
    for (const auto& [key, value] : object_.items()) {
        bool found = false;
        for (const auto k : known) found = found || key == k;
        for (const auto k : more) found = found || key == k;
        if (!found) throw ConfigError(where_ + ": unknown key '" + message_excerpt(key) + "'");
    }
}

void JsonFields::fail(std::string_view key, std::string_view expected) const {
    throw ConfigError(where_ + ": key '" + std::string(key) + "' must be " + std::string(expected));
}

std::string JsonFields::string(std::string_view key) const {
    const auto& v = object_.at(std::string(key));
    if (!v.is_string()) fail(key, "a string");
    std::string text = v.get<std::string>();
    if (text.find('\0') != std::string::npos) fail(key, "a string without NUL characters");
    return text;
}

double JsonFields::number(std::string_view key) const {
    const auto& v = object_.at(std::string(key));
    if (!v.is_number()) fail(key, "a number");
    return v.get<double>();
}

long long JsonFields::integer(std::string_view key) const {
    const auto& v = object_.at(std::string(key));
    if (!v.is_number_integer()) fail(key, "an integer");
    if (v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(std::numeric_limits<long long>::max())) {
        fail(key, "an integer of at most " + std::to_string(std::numeric_limits<long long>::max()));
    }
    return v.get<long long>();
}

long long JsonFields::integer(std::string_view key, long long min, long long max) const {
    const auto& v = object_.at(std::string(key));
    const std::string range = "an integer in " + std::to_string(min) + ".." + std::to_string(max);
    if (!v.is_number_integer()) fail(key, range);
    if (v.is_number_unsigned()) {
        const auto u = v.get<unsigned long long>();
        if (max < 0 || u > static_cast<unsigned long long>(max)) fail(key, range);
        return static_cast<long long>(u);
    }
    const auto n = v.get<long long>();
    if (n < min || n > max) fail(key, range);
    return n;
}

int JsonFields::int_integer(std::string_view key) const {
    return static_cast<int>(integer(key, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

bool JsonFields::boolean(std::string_view key) const {
    const auto& v = object_.at(std::string(key));
    if (!v.is_boolean()) fail(key, "true or false");
    return v.get<bool>();
}

nlohmann::json parse_json_unique_keys(std::string_view text) {
    // One set of keys per open object (an empty slot for an open array), innermost last.
    std::vector<std::set<std::string>> open;
    const auto check = [&open](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
        using E = nlohmann::json::parse_event_t;
        switch (event) {
            case E::object_start:
            case E::array_start:
                if (open.size() >= kMaxJsonDepth) {
                    throw JsonStructureError("nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
                }
                open.emplace_back();
                break;
            case E::object_end:
            case E::array_end:
                if (!open.empty()) open.pop_back();
                break;
            case E::key:
                if (!open.empty() && parsed.is_string() && !open.back().insert(parsed.get<std::string>()).second) {
                    throw JsonStructureError("key '" + message_excerpt(parsed.get<std::string>()) + "' appears twice");
                }
                break;
            case E::value:
                break;
        }
        return true;
    };
    return nlohmann::json::parse(text, check);
}

nlohmann::json parse_json_config(std::string_view text, const std::string& where) {
    try {
        return parse_json_unique_keys(text);
    } catch (const nlohmann::json::parse_error& e) {
        throw ConfigError(where + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
    } catch (const nlohmann::json::out_of_range&) {
        throw ConfigError(where + ": a number is out of range (beyond what a double holds, such as 1e400)");
    } catch (const nlohmann::json::exception&) {
        throw ConfigError(where + ": not valid JSON");
    } catch (const JsonStructureError& e) {
        throw ConfigError(where + ": " + e.what());
    }
}

std::string message_excerpt(std::string_view text, std::size_t max_chars) {
    std::string out;
    std::size_t shown = 0;
    for (const char ch : text) {
        if (shown == max_chars) {
            out += "...";
            break;
        }
        ++shown;
        const auto c = static_cast<unsigned char>(ch);
        if (c >= 0x20 && c < 0x7F && c != '\\') {
            out += ch;
        } else {
            char esc[5];
            std::snprintf(esc, sizeof esc, "\\x%02X", c);
            out += esc;
        }
    }
    return out;
}

}  // namespace reckon
