#include "common/config/json_fields.hpp"

#include <cmath>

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
        if (!found) throw ConfigError(where_ + ": unknown key '" + key + "'");
    }
}

void JsonFields::fail(std::string_view key, std::string_view expected) const {
    throw ConfigError(where_ + ": key '" + std::string(key) + "' must be " + std::string(expected));
}

std::string JsonFields::string(std::string_view key) const {
    const auto& v = object_.at(std::string(key));
    if (!v.is_string()) fail(key, "a string");
    return v.get<std::string>();
}

double JsonFields::number(std::string_view key) const {
    const auto& v = object_.at(std::string(key));
    if (!v.is_number()) fail(key, "a number");
    return v.get<double>();
}

long long JsonFields::integer(std::string_view key) const {
    const auto& v = object_.at(std::string(key));
    if (!v.is_number_integer()) fail(key, "an integer");
    return v.get<long long>();
}

bool JsonFields::boolean(std::string_view key) const {
    const auto& v = object_.at(std::string(key));
    if (!v.is_boolean()) fail(key, "true or false");
    return v.get<bool>();
}

nlohmann::json parse_json_config(std::string_view text, const std::string& where) {
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        throw ConfigError(where + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
    }
}

}  // namespace reckon
