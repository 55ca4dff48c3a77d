#include "gateway/commands/seed_group.hpp"

#include "gateway/commands/command.hpp"
#include "gateway/commands/flag_text.hpp"

#include <algorithm>

namespace reckon::gateway {

std::string seed_list(const std::vector<std::uint64_t>& seeds) {
    std::string s;
    for (const auto seed : seeds) s += (s.empty() ? "" : ",") + std::to_string(seed);
    return s;
}

std::string seed_label(const std::vector<std::uint64_t>& seeds) {
    std::string s;
    for (const auto seed : seeds) s += (s.empty() ? "" : "+") + std::to_string(seed);
    return s;
}

SeedGroup parse_seed_group(const std::string& text) {
    SeedGroup g;
    std::string list = text;
    if (const auto eq = text.find('='); eq != std::string::npos) {
        g.label = text.substr(0, eq);
        list = text.substr(eq + 1);
        if (g.label.empty() || g.label.find_first_of(",\"\r\n") != std::string::npos) {
            throw UsageError("--seeds '" + text + "': a label before '=' must be a non-empty name without commas or quotes");
        }
    }
    std::size_t pos = 0;
    while (pos <= list.size()) {
        const std::size_t comma = std::min(list.find(',', pos), list.size());
        const std::string item = list.substr(pos, comma - pos);
        pos = comma + 1;
        const auto seed = parse_number<std::uint64_t>(item);
        if (!seed) throw UsageError("--seeds '" + text + "': '" + item + "' is not a whole-number seed (expected [LABEL=]S,S,...)");
        if (std::find(g.seeds.begin(), g.seeds.end(), *seed) != g.seeds.end()) {
            throw UsageError("--seeds '" + text + "': seed " + item + " is listed twice");
        }
        g.seeds.push_back(*seed);
    }
    if (g.label.empty()) g.label = "seeds " + seed_label(g.seeds);
    return g;
}

}  // namespace reckon::gateway
