// The duty-cycle budget and the batch planner: the rules of each region, and a simulated hour of
// a node producing one fix a second that never exceeds the budget and never drops a fix.
#include "common/wire/duty_cycle.hpp"

#include "common/wire/lora_airtime.hpp"
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_position.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <map>

namespace reckon {
namespace {

TEST(DutyCycle, Eu868AllowsOnePercentOfAnyHour) {
    DutyCycleBudget b(RadioRegion::eu868);
    EXPECT_TRUE(b.can_send(0.0, 36.0));
    EXPECT_FALSE(b.can_send(0.0, 36.001));
    b.record(0.0, 30.0);
    EXPECT_TRUE(b.can_send(100.0, 6.0));
    EXPECT_FALSE(b.can_send(100.0, 6.5));
    // 6.5 s fit once 0.5 s of the first transmission have left the window ending at the end of
    // the new one: start + 6.5 - 3600 = 0.5.
    const auto wait = b.time_until_allowed(100.0, 6.5);
    ASSERT_TRUE(wait);
    EXPECT_NEAR(100.0 + *wait, 3594.0, 1e-6);
    EXPECT_TRUE(b.can_send(100.0 + *wait, 6.5));
    EXPECT_FALSE(b.can_send(100.0 + *wait - 0.01, 6.5));
    EXPECT_FALSE(b.time_until_allowed(0.0, 37.0));  // more than the whole allowance
    EXPECT_NEAR(b.used_s(20.0), 20.0, 1e-12);
    EXPECT_NEAR(b.used_s(3610.0), 20.0, 1e-9);
    EXPECT_THROW(b.record(-1.0, 1.0), std::invalid_argument);  // time went backwards
}

TEST(DutyCycle, Us915LimitsDwellOnly) {
    DutyCycleBudget b(RadioRegion::us915);
    EXPECT_TRUE(b.can_send(0.0, 0.4));
    EXPECT_FALSE(b.can_send(0.0, 0.41));
    EXPECT_FALSE(b.time_until_allowed(0.0, 0.41));
    for (int i = 0; i < 100000; ++i) b.record(i * 0.4, 0.4);  // back to back: no duty limit
    EXPECT_TRUE(b.can_send(40000.0, 0.4));
    DutyCycleBudget none(RadioRegion::none);
    EXPECT_TRUE(none.can_send(0.0, 100.0));
    EXPECT_EQ(parse_radio_region("eu868"), RadioRegion::eu868);
    EXPECT_EQ(parse_radio_region("none"), RadioRegion::none);
    EXPECT_FALSE(parse_radio_region("EU433"));
}

struct HourResult {
    std::size_t produced = 0, sent = 0, frames = 0, max_queue = 0, final_queue = 0, max_batch = 0;
    double airtime_s = 0.0, worst_window_s = 0.0;
};

/// One hour of 1 Hz walking fixes through the planner, every frame really encoded (v1, node 7)
/// to get its size and air time; the budget is checked from the transmissions afterwards.
HourResult simulate_hour(int sf, RadioRegion region) {
    LoraModulation mod;
    mod.spreading_factor = sf;
    DutyCycleBudget budget(region);
    BatchPlanner planner;
    std::deque<wire::v1::WireFix> queue;
    std::vector<std::pair<double, double>> sent;
    HourResult r;
    for (int step = 0; step < 3600 * 10; ++step) {  // 100 ms steps
        const double now = step * 0.1;
        if (step % 10 == 0) {
            const double t = now, heading = 0.3 * std::sin(t / 60.0);
            queue.push_back({static_cast<std::uint32_t>(std::lround(t * 100)), static_cast<std::int32_t>(std::lround(140 * t * std::cos(heading))),
                             static_cast<std::int32_t>(std::lround(140 * t * std::sin(heading))), 0,
                             static_cast<std::uint8_t>(std::lround(heading / (2 * 3.14159265358979) * 256) & 0xFF), false});
            ++r.produced;
        }
        std::map<std::size_t, std::optional<double>> memo;
        auto airtime_for = [&](std::size_t n) -> std::optional<double> {
            if (auto it = memo.find(n); it != memo.end()) return it->second;
            wire::v1::PositionBatch b;
            b.fixes.assign(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(n));
            const auto payload = wire::v1::encode_position_batch(b);
            const std::size_t bytes = payload.size() + 8;  // header, node id 7, counter, MIC
            std::optional<double> a;
            if (bytes <= wire::v1::kMaxFrameSize) a = time_on_air_s(mod, bytes);
            return memo[n] = a;
        };
        const std::size_t n = planner.fixes_for_next_frame(queue.size(), now, 1.0, budget, airtime_for);
        if (n > 0) {
            const double a = *airtime_for(n);
            EXPECT_TRUE(budget.can_send(now, a));
            budget.record(now, a);
            sent.emplace_back(now, a);
            queue.erase(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(n));
            r.sent += n;
            ++r.frames;
            r.airtime_s += a;
            r.max_batch = std::max(r.max_batch, n);
        }
        r.max_queue = std::max(r.max_queue, queue.size());
    }
    r.final_queue = queue.size();
    // The fullest window of the hour ends as some transmission ends.
    for (const auto& [start, a] : sent) {
        const double end = start + a;
        double in = 0;
        for (const auto& [s2, a2] : sent) in += std::max(0.0, std::min(s2 + a2, end) - std::max(s2, end - 3600.0));
        r.worst_window_s = std::max(r.worst_window_s, in);
    }
    std::cout << "SF" << sf << ": " << r.frames << " frames, " << r.sent << "/" << r.produced << " fixes sent, air time "
              << r.airtime_s << " s, fullest hour " << r.worst_window_s << " s, largest batch " << r.max_batch
              << ", queue max " << r.max_queue << " end " << r.final_queue << "\n";
    return r;
}

TEST(DutyCycle, SimulatedHourAtSf7StaysInBudgetAndKeepsUp) {
    const HourResult r = simulate_hour(7, RadioRegion::eu868);
    EXPECT_LE(r.worst_window_s, 36.0 + 1e-9);
    EXPECT_EQ(r.sent + r.final_queue, r.produced);  // nothing dropped
    EXPECT_LE(r.max_queue, 30u);                     // SF7 keeps up: batches of ~10-20 fixes
    EXPECT_GE(r.max_batch, 5u);                      // it batched rather than sending singles
}

TEST(DutyCycle, SimulatedHourAtSf12StaysInBudgetAndQueuesTheRest) {
    const HourResult r = simulate_hour(12, RadioRegion::eu868);
    EXPECT_LE(r.worst_window_s, 36.0 + 1e-9);
    EXPECT_EQ(r.sent + r.final_queue, r.produced);  // nothing dropped: the backlog waits
    EXPECT_EQ(r.max_batch, BatchPlanner{}.max_fixes_per_frame);  // full frames only
    // 36 s of SF12 carries a few full frames an hour: the queue must hold what 1 Hz produces
    // beyond that (bounded by the hour's production).
    EXPECT_LE(r.max_queue, 3600u);
    EXPECT_GT(r.sent, 100u);
}

TEST(DutyCycle, NoLimitSendsEachFixAtOnce) {
    const HourResult r = simulate_hour(7, RadioRegion::none);
    EXPECT_EQ(r.max_batch, 1u);
    EXPECT_LE(r.max_queue, 1u);
}

TEST(DutyCycle, PlannerWaitsWhenNoFrameFitsTheDwellTime) {
    DutyCycleBudget us(RadioRegion::us915);
    BatchPlanner p;
    LoraModulation sf12;
    sf12.spreading_factor = 12;
    auto airtime = [&](std::size_t n) -> std::optional<double> { return time_on_air_s(sf12, 18 + 3 * n); };
    EXPECT_EQ(p.fixes_for_next_frame(10, 0.0, 1.0, us, airtime), 0u);
    EXPECT_EQ(p.fixes_for_next_frame(0, 0.0, 1.0, DutyCycleBudget(RadioRegion::none), airtime), 0u);
}

}  // namespace
}  // namespace reckon
