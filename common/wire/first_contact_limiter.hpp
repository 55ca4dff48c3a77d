#pragma once
// How often a receiver may run the costly part of a first-contact search for one node. Pure:
// the caller passes the time; nothing here reads a clock.
#include <algorithm>
#include <cstdint>
#include <map>

namespace reckon::wire::v1 {

/// A token bucket per node id. A first contact beyond the counter's first round costs
/// kFirstContactRounds MICs; forged frames for a keyed node not yet heard would otherwise buy
/// that price at will. Each node gets `burst` searches at once and `searches_per_s` after that.
/// Only keyed nodes reach the search, so the table holds at most one bucket per trusted key.
class FirstContactLimiter {
public:
    struct Params {
        std::int64_t searches_per_s = 2;  ///< refill rate per node
        std::int64_t burst = 4;           ///< searches a node may spend at once (bucket size)
    };

    FirstContactLimiter() = default;
    explicit FirstContactLimiter(Params p) : p_(p) {}

    /// Takes one search for `node_id` at `now_ms` (any monotonic-enough milliseconds; a step
    /// back restarts the refill from there, never minting more than `burst`). False: throttled.
    bool try_take(std::uint16_t node_id, std::int64_t now_ms) {
        constexpr std::int64_t kMilli = 1000;  // tokens are counted in thousandths
        const std::int64_t capacity = std::max<std::int64_t>(p_.burst, 0) * kMilli;
        auto [it, fresh] = buckets_.try_emplace(node_id, Bucket{capacity, now_ms});
        Bucket& b = it->second;
        if (!fresh) {
            const std::int64_t elapsed_ms = std::max<std::int64_t>(now_ms - b.last_ms, 0);
            // elapsed_ms * rate thousandths per ms == rate per s; saturate before multiplying.
            const std::int64_t cap_ms = p_.searches_per_s > 0 ? capacity / p_.searches_per_s + 1 : 0;
            b.tokens_milli = std::min(capacity, b.tokens_milli + std::min(elapsed_ms, cap_ms) * std::max<std::int64_t>(p_.searches_per_s, 0));
            b.last_ms = now_ms;
        }
        if (b.tokens_milli < kMilli) return false;
        b.tokens_milli -= kMilli;
        return true;
    }

    const Params& params() const { return p_; }

private:
    struct Bucket {
        std::int64_t tokens_milli;
        std::int64_t last_ms;
    };
    Params p_;
    std::map<std::uint16_t, Bucket> buckets_;
};

}  // namespace reckon::wire::v1
