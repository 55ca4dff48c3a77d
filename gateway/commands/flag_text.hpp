#pragma once

#include "gateway/commands/command.hpp"

#include <algorithm>
#include <charconv>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <vector>

namespace reckon::gateway {

/// The whole of `text` as a number of type T, or std::nullopt (empty, trailing junk, out of range).
template <typename T>
std::optional<T> parse_number(const std::string& text) {
    T v{};
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc{} || end != text.data() + text.size()) return std::nullopt;
    return v;
}

/// "a, b, c": a list of names for a usage message.
inline std::string joined(const std::vector<std::string>& names) {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
}

/// The names of a comma-separated flag value, in the order given (an empty value is one empty
/// name). Each is handed to `check`, which throws UsageError for a name its flag does not take;
/// a name given twice is a UsageError "FLAG: 'NAME' is listed twice".
template <typename Check>
std::vector<std::string> parse_name_list(const std::string& text, const std::string& flag, Check check) {
    std::vector<std::string> names;
    std::set<std::string> seen;
    std::size_t pos = 0;
    while (pos <= text.size()) {
        const std::size_t comma = std::min(text.find(',', pos), text.size());
        std::string name = text.substr(pos, comma - pos);
        pos = comma + 1;
        check(name);
        if (!seen.insert(name).second) throw UsageError(flag + ": '" + name + "' is listed twice");
        names.push_back(std::move(name));
    }
    return names;
}

}  // namespace reckon::gateway
