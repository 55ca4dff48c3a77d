#include "common/wire/duty_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace reckon {

std::optional<RadioRegion> parse_radio_region(std::string_view name) noexcept {
    if (name == "eu868") return RadioRegion::eu868;
    if (name == "us915") return RadioRegion::us915;
    if (name == "none") return RadioRegion::none;
    return std::nullopt;
}

RegionRules region_rules(RadioRegion r) noexcept {
    switch (r) {
        case RadioRegion::eu868: return {0.01, 3600.0, 0.0};
        case RadioRegion::us915: return {1.0, 3600.0, 0.4};
        case RadioRegion::none: return {1.0, 3600.0, 0.0};
    }
    return {};
}

double DutyCycleBudget::overlap_s(double end_s) const {
    const double begin_s = end_s - rules_.window_s;
    double sum = 0.0;
    for (const Tx& t : sent_) {
        const double a = std::max(t.start_s, begin_s), b = std::min(t.start_s + t.airtime_s, end_s);
        if (b > a) sum += b - a;
    }
    return sum;
}

double DutyCycleBudget::used_s(double now_s) const { return overlap_s(now_s); }

bool DutyCycleBudget::can_send(double now_s, double airtime_s) const {
    if (!(airtime_s >= 0.0)) return false;
    if (rules_.max_dwell_s > 0.0 && airtime_s > rules_.max_dwell_s) return false;
    if (rules_.duty_fraction >= 1.0) return true;
    // Booked air time only leaves the window as the window slides, while this transmission's
    // share grows as fast: the fullest window is the one ending as the transmission ends.
    return overlap_s(now_s + airtime_s) + airtime_s <= rules_.duty_fraction * rules_.window_s;
}

void DutyCycleBudget::record(double now_s, double airtime_s) {
    if (!sent_.empty() && now_s < sent_.back().start_s) throw std::invalid_argument("duty cycle: time went backwards");
    sent_.push_back({now_s, airtime_s});
    while (!sent_.empty() && sent_.front().start_s + sent_.front().airtime_s < now_s - rules_.window_s) sent_.pop_front();
}

std::optional<double> DutyCycleBudget::time_until_allowed(double now_s, double airtime_s) const {
    if (!(airtime_s >= 0.0)) return std::nullopt;
    if (rules_.max_dwell_s > 0.0 && airtime_s > rules_.max_dwell_s) return std::nullopt;
    if (rules_.duty_fraction < 1.0 && airtime_s > rules_.duty_fraction * rules_.window_s) return std::nullopt;
    if (can_send(now_s, airtime_s)) return 0.0;
    // The booked air time in the window is piecewise linear in the start time, with corners where
    // a transmission's start or end leaves the window: find the first segment that ends allowed,
    // then bisect inside it (on the allowed side, so the answer always passes can_send).
    std::vector<double> corners;
    for (const Tx& t : sent_) {
        for (double edge : {t.start_s, t.start_s + t.airtime_s}) {
            const double d = edge + rules_.window_s - airtime_s - now_s;
            if (d > 0.0) corners.push_back(d);
        }
    }
    std::sort(corners.begin(), corners.end());
    double lo = 0.0;
    for (double hi : corners) {
        if (can_send(now_s + hi, airtime_s)) {
            for (int i = 0; i < 60; ++i) {
                const double mid = 0.5 * (lo + hi);
                (can_send(now_s + mid, airtime_s) ? hi : lo) = mid;
            }
            return hi;
        }
        lo = hi;
    }
    return std::nullopt;  // unreachable: past the last corner the window is empty
}

std::size_t BatchPlanner::fixes_for_next_frame(std::size_t queued, double now_s, double fix_interval_s,
                                               const DutyCycleBudget& budget,
                                               const std::function<std::optional<double>(std::size_t)>& airtime_for) const {
    if (queued == 0) return 0;
    const RegionRules& rules = budget.rules();
    const std::size_t cap = std::min(queued, max_fixes_per_frame);
    // The most fixes one frame can carry (frames that do not fit 255 bytes or the dwell time have
    // no air time).
    std::size_t n_max = 0;
    for (std::size_t n = cap; n >= 1; --n) {
        const auto a = airtime_for(n);
        if (a && (rules.max_dwell_s <= 0.0 || *a <= rules.max_dwell_s)) {
            n_max = n;
            break;
        }
    }
    if (n_max == 0) return 0;
    // The smallest batch whose frames, one every n fix intervals, the duty share sustains.
    std::size_t n_sustainable = max_fixes_per_frame;
    if (rules.duty_fraction >= 1.0 || !(fix_interval_s > 0.0)) {
        n_sustainable = 1;
    } else {
        for (std::size_t n = 1; n <= n_max; ++n) {
            const auto a = airtime_for(n);
            if (a && *a <= 0.9 * rules.duty_fraction * static_cast<double>(n) * fix_interval_s) {
                n_sustainable = n;
                break;
            }
        }
    }
    if (n_max < std::min(n_sustainable, max_fixes_per_frame)) return 0;  // wait for more fixes
    const auto a = airtime_for(n_max);
    return budget.can_send(now_s, *a) ? n_max : 0;
}

}  // namespace reckon
