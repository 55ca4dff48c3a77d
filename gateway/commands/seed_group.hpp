#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace reckon::gateway {

/// One group of seeds whose runs `analyze --dataset` averages together (tuning, validation).
struct SeedGroup {
    std::string label;
    std::vector<std::uint64_t> seeds;
};

/// "1,2": the seeds as --seeds takes them.
std::string seed_list(const std::vector<std::uint64_t>& seeds);

/// A group's default label, "1+2": no comma, so that it is one CSV cell.
std::string seed_label(const std::vector<std::uint64_t>& seeds);

/// `[LABEL=]S,S,...` (one --seeds value): a group of whole-number seeds, each once; without a
/// label, "seeds " + seed_label(). Throws UsageError naming --seeds for anything else.
SeedGroup parse_seed_group(const std::string& text);

}  // namespace reckon::gateway
