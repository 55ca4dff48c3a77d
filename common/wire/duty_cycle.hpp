#pragma once
// Regional transmit-time limits and the bookkeeping a node needs to obey them, pure: the caller
// supplies the times (seconds on any monotonic clock) and records what it sent.
#include <cstddef>
#include <deque>
#include <functional>
#include <optional>
#include <string_view>

namespace reckon {

enum class RadioRegion {
    eu868,  ///< ETSI EN 300 220 sub-band g1: 1 % duty cycle, checked over a sliding hour
    us915,  ///< FCC 15.247: at most 400 ms dwell time per transmission, no duty-cycle limit
    none,   ///< no limit (lab, virtual air)
};

std::optional<RadioRegion> parse_radio_region(std::string_view name) noexcept;  ///< "eu868", "us915", "none"

struct RegionRules {
    double duty_fraction = 1.0;  ///< share of any window the node may transmit
    double window_s = 3600.0;    ///< the sliding window the share is measured over
    double max_dwell_s = 0.0;    ///< longest single transmission; 0 = unlimited
};

RegionRules region_rules(RadioRegion r) noexcept;

/// The transmissions of the last window, and whether another one fits: for any window of
/// window_s ending at any time, the air time inside it stays <= duty_fraction * window_s.
class DutyCycleBudget {
public:
    explicit DutyCycleBudget(RadioRegion region) : DutyCycleBudget(region_rules(region)) {}
    explicit DutyCycleBudget(RegionRules rules) : rules_(rules) {}

    const RegionRules& rules() const noexcept { return rules_; }
    /// Whether a transmission of `airtime_s` starting at `now_s` keeps within the rules.
    bool can_send(double now_s, double airtime_s) const;
    /// Books a transmission; times must not go backwards (std::invalid_argument otherwise).
    void record(double now_s, double airtime_s);
    /// Seconds from now until can_send holds (0 if it does now); std::nullopt if it never will
    /// (longer than the dwell limit or than the whole window's allowance).
    std::optional<double> time_until_allowed(double now_s, double airtime_s) const;
    /// Air time booked inside [now_s - window_s, now_s].
    double used_s(double now_s) const;

private:
    /// Booked air time overlapping [end_s - window_s, end_s].
    double overlap_s(double end_s) const;
    RegionRules rules_;
    struct Tx {
        double start_s, airtime_s;
    };
    std::deque<Tx> sent_;
};

/// How many of `queued` fixes the next position batch should carry, or 0 to wait.
/// `airtime_for(n)` is the time on air of a frame with the oldest n queued fixes (the caller
/// encodes them), `fix_interval_s` the node's fix period. The rule: never drop, batch more when
/// the budget is short. A frame is sent as soon as the budget allows one with at least the
/// sustainable batch size (the smallest n whose frames every n intervals use at most 90 % of the
/// duty share) and it carries as many queued fixes as fit into one frame (255 bytes, dwell limit),
/// so a backlog drains in the largest frames.
struct BatchPlanner {
    std::size_t max_fixes_per_frame = 64;  ///< the payload cap; a 64-fix walking batch is ~200 bytes

    std::size_t fixes_for_next_frame(std::size_t queued, double now_s, double fix_interval_s, const DutyCycleBudget& budget,
                                     const std::function<std::optional<double>(std::size_t)>& airtime_for) const;
};

}  // namespace reckon
