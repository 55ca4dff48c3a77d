// The uplink scheduler against a simulated gateway: the duty budget is never exceeded (checked
// from the transmissions with a sliding-window sum of its own), every fix arrives exactly once
// through a lossy link with a 60 s outage, live fixes keep flowing while a backlog drains, and the
// bounded queue gives up its oldest fixes.
#include "common/wire/uplink_scheduler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>

namespace reckon::wire::v1 {
namespace {

WireFix walking_fix(double t_s) {
    const double heading = 0.3 * std::sin(t_s / 60.0);
    WireFix f;
    f.t_10ms = static_cast<std::uint32_t>(std::lround(t_s * 100));
    f.x_cm = static_cast<std::int32_t>(std::lround(140 * t_s * std::cos(heading)));
    f.y_cm = static_cast<std::int32_t>(std::lround(140 * t_s * std::sin(heading)));
    f.heading = static_cast<std::uint8_t>(std::lround(heading / (2 * 3.14159265358979) * 256) & 0xFF);
    return f;
}

using FixKey = std::pair<std::uint16_t, std::uint32_t>;  // track, t_10ms: a fix's identity at the gateway

/// The gateway's side, as gateway/ingest does it from the bytes on air: places the counter's low
/// bits (8 or 16, by the frame's form) above the last counter it accepted and a wrapped key time
/// next to the newest fix it stored of the track (refusing the frame when it has none), keeps
/// each fix once, and answers a status or an ack with a receipt of the counters it accepted.
struct SimGateway {
    std::set<std::uint32_t> accepted;
    std::map<FixKey, int> stored;  // how often each fix arrived
    std::map<std::uint16_t, std::uint32_t> newest_time;  // per track
    std::size_t duplicates = 0, refused = 0, short_counters = 0, wrapped_times = 0;
    std::optional<PositionBatch> last_batch;  // the newest batch accepted, its times placed

    /// Returns the receipt to send back, if the frame calls for one.
    std::optional<Receipt> hear(const ScheduledFrame& f) {
        const unsigned bits = f.form.short_counter ? 8 : 16;
        const std::optional<std::uint32_t> last = accepted.empty() ? std::nullopt : std::optional(*accepted.rbegin());
        const auto placed = reconstruct_counter(last, static_cast<std::uint16_t>(f.counter & ((1u << bits) - 1)), bits);
        EXPECT_EQ(placed, std::optional(f.counter)) << "the gateway would misplace counter " << f.counter;
        EXPECT_FALSE(accepted.count(f.counter)) << "counter " << f.counter << " used twice";
        if (f.type == FrameType::position_batch) {
            PositionBatch b;
            EXPECT_FALSE(decode_position_batch(f.payload, b, f.form.wrapped_time));
            EXPECT_EQ(b.fixes.size(), f.fixes);
            if (b.key_time_wrapped) {
                const auto ref = newest_time.find(b.track_id);
                if (ref == newest_time.end() || !resolve_wrapped_time(b, ref->second)) {
                    ++refused;  // not accepted: the next receipt shows the frame missing
                    return std::nullopt;
                }
                ++wrapped_times;
            }
            if (f.form.short_counter) ++short_counters;
            for (const WireFix& w : b.fixes) {
                if (stored[{b.track_id, w.t_10ms}]++ > 0) ++duplicates;
                std::uint32_t& n = newest_time.try_emplace(b.track_id, w.t_10ms).first->second;
                n = std::max(n, w.t_10ms);
            }
            accepted.insert(f.counter);
            last_batch = b;
            return std::nullopt;
        }
        accepted.insert(f.counter);
        const std::uint32_t newest = *accepted.rbegin();
        Receipt r;
        r.newest_counter_low = static_cast<std::uint16_t>(newest);
        for (std::uint32_t i = 0; i < 32 && i < newest; ++i) {
            if (accepted.count(newest - 1 - i)) r.earlier |= 1u << i;
        }
        return r;
    }
};

struct Tx {
    double start_s, airtime_s;
};

/// The largest air time inside any window of `window_s` (the fullest windows end where a
/// transmission ends), summed directly from the transmissions.
double worst_window_s(const std::vector<Tx>& sent, double window_s) {
    double worst = 0.0;
    for (const Tx& end : sent) {
        const double e = end.start_s + end.airtime_s, b = e - window_s;
        double sum = 0.0;
        for (const Tx& t : sent) sum += std::max(0.0, std::min(t.start_s + t.airtime_s, e) - std::max(t.start_s, b));
        worst = std::max(worst, sum);
    }
    return worst;
}

struct Air {
    double loss = 0.0;  // each frame, either way
    double outage_from_s = -1.0, outage_to_s = -1.0;
    std::mt19937 rng{7};
    bool passes(double now_s) {
        if (now_s >= outage_from_s && now_s < outage_to_s) return false;
        return std::uniform_real_distribution<double>(0.0, 1.0)(rng) >= loss;
    }
};

struct RunResult {
    std::vector<Tx> sent;
    std::size_t produced = 0, max_batch = 0, frames = 0, statuses = 0;
    bool was_down = false;
    double airtime_s = 0.0;
};

/// Steps of 100 ms: a fix every `fix_interval_s` until `produce_until_s`, the scheduler polled
/// every step, frames through `air` to `gw` and receipts back.
RunResult run(UplinkScheduler& s, SimGateway& gw, Air& air, double until_s, double produce_until_s,
              double fix_interval_s, std::uint16_t track = 1) {
    RunResult r;
    const int steps = static_cast<int>(std::lround(until_s * 10));
    const int every = static_cast<int>(std::lround(fix_interval_s * 10));
    for (int step = 0; step < steps; ++step) {
        const double now = step * 0.1;
        if (step % every == 0 && now < produce_until_s) {
            s.add_fix(track, false, walking_fix(now));
            ++r.produced;
        }
        if (!s.link_up(now)) r.was_down = true;
        if (auto f = s.poll(now, StatusReport{})) {
            r.sent.push_back({now, f->airtime_s});
            r.airtime_s += f->airtime_s;
            ++r.frames;
            if (f->type == FrameType::status) ++r.statuses;
            r.max_batch = std::max(r.max_batch, f->fixes);
            if (air.passes(now)) {
                if (auto receipt = gw.hear(*f); receipt && air.passes(now)) {
                    s.on_authentic_downlink();
                    s.on_receipt(*receipt);
                }
            }
        }
    }
    return r;
}

UplinkSchedulerConfig eu868(int sf) {
    UplinkSchedulerConfig c;
    c.node_id = 7;
    c.region = RadioRegion::eu868;
    c.modulation.spreading_factor = sf;
    return c;
}

class SchedulerHour : public ::testing::TestWithParam<int> {};

TEST_P(SchedulerHour, NeverExceedsTheEu868BudgetAndNeverDrops) {
    const int sf = GetParam();
    UplinkScheduler s(eu868(sf));
    SimGateway gw;
    Air air;
    const RunResult r = run(s, gw, air, 3600.0, 3600.0, 1.0);
    const double worst = worst_window_s(r.sent, 3600.0);
    EXPECT_LE(worst, 36.0 + 1e-9) << "SF" << sf;
    EXPECT_EQ(s.stats().fixes_dropped, 0u);
    // Every fix is confirmed (so at the gateway) or still held by the node.
    EXPECT_EQ(s.stats().fixes_confirmed + s.fixes_held(), r.produced);
    EXPECT_GE(gw.stored.size(), s.stats().fixes_confirmed);
    EXPECT_EQ(gw.duplicates, 0u);
    EXPECT_EQ(gw.refused, 0u);
    std::cout << "[ SF" << sf << " hour ] frames " << r.frames << " (statuses " << r.statuses << "), air time "
              << r.airtime_s << " s, worst window " << worst << " s, fixes at gateway " << gw.stored.size() << " / "
              << r.produced << ", largest batch " << r.max_batch << ", still held " << s.fixes_held() << "\n";
    if (sf == 7) {
        // SF7 carries a 1 Hz walk within the budget: nearly everything arrives within the hour.
        EXPECT_GT(gw.stored.size(), r.produced - 60);
        const std::size_t batches = r.frames - r.statuses;
        EXPECT_GT(gw.short_counters, batches * 9 / 10) << "receipts flow: batches take the 1-byte counter";
        EXPECT_GT(gw.wrapped_times, batches * 9 / 10);
    } else {
        // SF12: the budget is the limit; batches are as large as they get.
        EXPECT_EQ(r.max_batch, 64u);
        EXPECT_GT(worst, 30.0) << "the budget should be used, not wasted";
    }
}

INSTANTIATE_TEST_SUITE_P(Sf, SchedulerHour, ::testing::Values(7, 12));

TEST(UplinkScheduler, LossyLinkWithA60SecondOutageDeliversEveryFixExactlyOnce) {
    UplinkSchedulerConfig c = eu868(7);
    c.status_interval_s = 10.0;
    UplinkScheduler s(c);
    SimGateway gw;
    Air air;
    air.loss = 0.2;
    air.outage_from_s = 300.0;
    air.outage_to_s = 360.0;
    // 15 minutes of 2 Hz fixes, then time to drain.
    RunResult r = run(s, gw, air, 2400.0, 900.0, 0.5);
    EXPECT_TRUE(r.was_down) << "the outage should have been noticed";
    EXPECT_TRUE(s.link_up(2400.0));
    EXPECT_EQ(s.fixes_held(), 0u) << "queue " << s.queue_depth() << ", unconfirmed " << s.fixes_unconfirmed();
    ASSERT_EQ(gw.stored.size(), r.produced);
    for (const auto& [key, times] : gw.stored) EXPECT_GE(times, 1);
    EXPECT_GT(s.stats().fixes_resent, 0u);
    EXPECT_EQ(s.stats().fixes_dropped, 0u);
    EXPECT_EQ(s.stats().fixes_confirmed, r.produced) << "each fix is confirmed exactly once";
    EXPECT_LE(worst_window_s(r.sent, 3600.0), 36.0 + 1e-9);
    EXPECT_EQ(gw.refused, 0u);
    EXPECT_GT(gw.short_counters, 0u);
    EXPECT_GT(gw.wrapped_times, 0u);
    std::cout << "[ lossy ] " << r.produced << " fixes, " << r.frames << " frames, resent " << s.stats().fixes_resent
              << ", duplicates at the gateway " << gw.duplicates << "\n";
}

TEST(UplinkScheduler, WhileDownOnlyProbesGoOutAndAnyDownlinkBringsItBack) {
    UplinkSchedulerConfig c = eu868(7);
    c.status_interval_s = 5.0;
    c.answer_timeout_s = 2.0;
    UplinkScheduler s(c);
    EXPECT_TRUE(s.link_up(0.0));
    std::vector<double> statuses;
    std::size_t batches_while_down = 0;
    for (int step = 0; step < 600; ++step) {  // 60 s, nobody answers
        const double now = step * 0.1;
        if (step % 10 == 0) s.add_fix(1, false, walking_fix(now));
        const bool down = !s.link_up(now);
        if (auto f = s.poll(now, {})) {
            if (f->type == FrameType::status) statuses.push_back(now);
            if (f->type == FrameType::position_batch && down) ++batches_while_down;
        }
    }
    EXPECT_FALSE(s.link_up(60.0));
    EXPECT_EQ(batches_while_down, 0u);
    ASSERT_GE(statuses.size(), 4u);
    for (std::size_t i = 1; i < statuses.size(); ++i) EXPECT_GE(statuses[i] - statuses[i - 1], 5.0 - 1e-9);
    // Down after the third unanswered status (sent at 0, 5, 10 s; unanswered from 12 s).
    EXPECT_EQ(s.queue_depth() + s.fixes_unconfirmed() + s.fixes_pending(), 60u);
    EXPECT_GE(s.queue_depth(), 45u) << "fixes made while down wait in the store-and-forward queue";
    EXPECT_EQ(s.stats().fixes_backlogged, s.queue_depth());
    EXPECT_EQ(s.stats().fixes_resent, 0u) << "nothing was shown missing by a receipt";
    s.on_authentic_downlink();
    EXPECT_TRUE(s.link_up(60.0));
}

TEST(UplinkScheduler, LiveFixesKeepFlowingWhileABacklogDrains) {
    UplinkScheduler s(eu868(7));
    // 20000 fixes of an earlier track, kept from before a restart: more than an hour's budget
    // can carry beside the live track.
    constexpr std::uint64_t kStored = 20000;
    for (std::uint64_t i = 0; i < kStored; ++i) s.restore_fix({i + 1, 4, true, walking_fix(static_cast<double>(i))});
    EXPECT_EQ(s.next_fix_id(), kStored + 1);
    SimGateway gw;
    std::map<std::uint32_t, double> made_at;  // live fix time -> when made
    double worst_latency_s = 0.0;
    std::vector<Tx> sent;
    std::size_t live_batches_while_draining = 0, backlog_batches = 0;
    for (int step = 0; step < 36000; ++step) {
        const double now = step * 0.1;
        if (step % 10 == 0) {
            const WireFix f = walking_fix(now);
            s.add_fix(5, false, f);
            made_at[f.t_10ms] = now;
        }
        const bool draining = s.queue_depth() > 0;
        if (auto f = s.poll(now, {})) {
            sent.push_back({now, f->airtime_s});
            gw.last_batch.reset();
            const auto receipt = gw.hear(*f);
            if (f->type == FrameType::position_batch) {
                if (f->backlog) ++backlog_batches;
                if (!f->backlog && draining) ++live_batches_while_draining;
                ASSERT_TRUE(gw.last_batch) << "a lossless link accepts every batch";
                if (gw.last_batch->track_id == 5) {
                    for (const WireFix& w : gw.last_batch->fixes) {
                        worst_latency_s = std::max(worst_latency_s, now - made_at.at(w.t_10ms));
                    }
                }
            }
            if (receipt) {
                s.on_authentic_downlink();
                s.on_receipt(*receipt);
            }
        }
    }
    std::size_t old_track = 0;
    for (const auto& [key, n] : gw.stored) old_track += key.first == 4;
    EXPECT_GT(old_track, 1200u) << "the backlog drains, in its quarter of the budget";
    EXPECT_GT(s.queue_depth(), 0u) << "an hour is not enough for all of it";
    std::size_t live = 0;
    for (const auto& [key, n] : gw.stored) live += key.first == 5;
    EXPECT_GT(live, 3400u) << "live batches went out between the backlog's";
    EXPECT_GT(live_batches_while_draining, 40u);
    // The live track waits at most a few batch periods while the backlog drains.
    EXPECT_LT(worst_latency_s, 90.0);
    EXPECT_LE(worst_window_s(sent, 3600.0), 36.0 + 1e-9);
    std::cout << "[ drain ] backlog batches " << backlog_batches << " (" << old_track << " stored fixes), live batches "
              << live_batches_while_draining << " (" << live << " fixes), worst live latency " << worst_latency_s << " s\n";
}

// The compact forms (1-byte counter, 2-byte key time) go out only where the receipts prove the
// gateway can place them, and stop where that proof runs out.
TEST(UplinkScheduler, CompactFormsOnlyWhereReceiptsProveTheGatewayCanPlaceThem) {
    UplinkSchedulerConfig c;
    c.region = RadioRegion::none;
    c.status_interval_s = 1e6;             // one status, at the start
    c.statuses_until_down = 1000000;       // no receipts, and still up
    c.unconfirmed_frames_for_status = 1000000;
    UplinkScheduler s(c);
    ASSERT_EQ(s.poll(0.0, {})->type, FrameType::status);  // counter 0
    std::map<std::uint32_t, ScheduledFrame> sent;           // by counter
    double now = 200.0;
    auto next_batch = [&] {
        s.add_fix(1, false, walking_fix(now));
        auto f = s.poll(now, {});
        now += 1.0;
        EXPECT_TRUE(f && f->type == FrameType::position_batch && f->fixes == 1);
        sent[f->counter] = *f;
        return *f;
    };
    const ScheduledFrame first = next_batch();  // counter 1: nothing confirmed yet
    EXPECT_EQ(first.form, FrameForm{});
    Receipt r;
    r.newest_counter_low = 1;
    r.earlier = 1;  // counter 0 too
    s.on_authentic_downlink();
    s.on_receipt(r);
    const ScheduledFrame second = next_batch();  // counter 2, fix at 201 s: both forms
    EXPECT_EQ(second.form, (FrameForm{true, true}));
    // Without further receipts the short counter lasts while within 255 of counter 1, the
    // wrapped time while within 327.67 s of the confirmed fix (200 s).
    std::optional<std::uint32_t> last_short, last_wrapped;
    for (int i = 0; i < 400; ++i) {
        const ScheduledFrame f = next_batch();
        if (f.form.short_counter) last_short = f.counter;
        if (f.form.wrapped_time) last_wrapped = f.counter;
    }
    EXPECT_EQ(last_short, 256u);
    // Counter n carries the fix at 199 + n s; the last within 32767 ticks of 200 s is at 527 s.
    EXPECT_EQ(last_wrapped, 328u);
    EXPECT_EQ(s.stats().short_counter_frames, 255u);
    // A receipt that shows counter 300 and none of the 31 before it: frames 2..299 are missing
    // and go again as backlog, in the long time form; the live track takes the compact forms
    // again, now proved against counter 300.
    r.newest_counter_low = 300;
    r.earlier = 0;
    s.on_authentic_downlink();
    s.on_receipt(r);
    EXPECT_GT(s.queue_depth(), 250u);
    std::size_t backlog = 0, live = 0;
    for (int i = 0; i < 40; ++i) {
        s.add_fix(1, false, walking_fix(now));
        for (int k = 0; k < 2; ++k) {
            auto f = s.poll(now, {});
            if (!f) continue;
            EXPECT_FALSE(f->backlog && f->form.wrapped_time) << "a re-sent batch never wraps its time";
            if (f->backlog) ++backlog;
            if (!f->backlog) {
                ++live;
                EXPECT_EQ(f->form.short_counter, f->counter - 300 <= 255);
            }
        }
        now += 1.0;
    }
    EXPECT_GT(backlog, 0u);
    EXPECT_GT(live, 0u);
}

TEST(UplinkScheduler, BoundedQueueDropsTheOldestAndCountsThem) {
    UplinkSchedulerConfig c = eu868(7);
    c.queue_limit = 100;
    UplinkScheduler s(c);
    std::vector<std::uint64_t> dropped;
    for (int i = 0; i < 250; ++i) {
        const auto d = s.add_fix(1, false, walking_fix(i));
        dropped.insert(dropped.end(), d.begin(), d.end());
        (void)s.poll(i, {});  // some go on air, never confirmed
    }
    EXPECT_EQ(s.fixes_held(), 100u);
    EXPECT_EQ(s.stats().fixes_dropped, 150u);
    ASSERT_EQ(dropped.size(), 150u);
    for (std::size_t i = 0; i < dropped.size(); ++i) EXPECT_EQ(dropped[i], i + 1) << "oldest first";
    // The oldest of those still held is fix 151, wherever it is (sent or waiting).
    SimGateway gw;
    Air air;
    run(s, gw, air, 3000.0, 0.0, 1.0);
    ASSERT_EQ(gw.stored.size(), 100u);
    EXPECT_EQ(gw.stored.begin()->first.second, walking_fix(150).t_10ms);
    UplinkSchedulerConfig zero;
    zero.queue_limit = 0;
    EXPECT_THROW(UplinkScheduler{zero}, std::invalid_argument);
}

TEST(UplinkScheduler, ABatchHoldsOneTrackAndFlagWithIncreasingTimes) {
    UplinkSchedulerConfig c;
    c.region = RadioRegion::none;
    UplinkScheduler s(c);
    ASSERT_TRUE(s.poll(0.0, {}));  // the first status
    s.add_fix(1, false, walking_fix(1));
    s.add_fix(1, false, walking_fix(2));
    s.add_fix(1, true, walking_fix(3));   // recording starts
    s.add_fix(2, true, walking_fix(4));   // new track
    s.add_fix(2, true, walking_fix(4));   // same time again: a new batch
    std::vector<PositionBatch> batches;
    for (int i = 0; i < 10; ++i) {
        if (auto f = s.poll(1.0 + i, {})) {
            ASSERT_EQ(f->type, FrameType::position_batch);
            PositionBatch b;
            ASSERT_FALSE(decode_position_batch(f->payload, b, f->form.wrapped_time));
            ASSERT_FALSE(f->form.wrapped_time) << "no receipt yet: the long form";
            batches.push_back(b);
        }
    }
    ASSERT_EQ(batches.size(), 4u);
    EXPECT_EQ(batches[0].fixes.size(), 2u);
    EXPECT_FALSE(batches[0].recording);
    EXPECT_EQ(batches[1].fixes.size(), 1u);
    EXPECT_TRUE(batches[1].recording);
    EXPECT_EQ(batches[2].track_id, 2);
    EXPECT_EQ(batches[3].fixes.front(), walking_fix(4));
}

TEST(UplinkScheduler, AcksGoFirstAndCountersIncrease) {
    UplinkSchedulerConfig c = eu868(7);
    c.first_counter = 500;
    UplinkScheduler s(c);
    s.queue_ack({9, AckResult::refused});
    const auto a = s.poll(0.0, {});
    ASSERT_TRUE(a);
    EXPECT_EQ(a->type, FrameType::command_ack);
    EXPECT_EQ(a->counter, 500u);
    CommandAck ack;
    ASSERT_FALSE(decode_ack(a->payload, ack));
    EXPECT_EQ(ack, (CommandAck{9, AckResult::refused}));
    const auto st = s.poll(0.1, {});
    ASSERT_TRUE(st);
    EXPECT_EQ(st->type, FrameType::status);
    EXPECT_EQ(st->counter, 501u);
    EXPECT_EQ(s.next_counter(), 502u);
}

TEST(UplinkScheduler, FramesOutOfTheReceiptWindowAreSentAgain) {
    UplinkSchedulerConfig c;
    c.region = RadioRegion::none;
    c.status_interval_s = 1000.0;
    c.unconfirmed_frames_for_status = 1000;
    UplinkScheduler s(c);
    ASSERT_TRUE(s.poll(0.0, {}));  // status, counter 0
    // 40 single-fix batches (counters 1..40) of which the gateway hears only the last.
    for (int i = 1; i <= 40; ++i) {
        s.add_fix(1, false, walking_fix(i));
        s.add_fix(2, false, walking_fix(i));  // another track: one fix per batch
        ASSERT_TRUE(s.poll(i, {}));
        ASSERT_TRUE(s.poll(i + 0.5, {}));
    }
    EXPECT_EQ(s.frames_unconfirmed(), 80u);
    Receipt r;
    r.newest_counter_low = 80;
    r.earlier = 1u << 3;  // counter 76 accepted too
    const auto confirmed = s.on_receipt(r);
    EXPECT_EQ(confirmed.size(), 2u);
    EXPECT_EQ(s.queue_depth(), 78u) << "the other 78 fixes go back to be sent again";
    EXPECT_EQ(s.stats().fixes_resent, 78u);
    EXPECT_EQ(s.frames_unconfirmed(), 0u);
}

TEST(UplinkScheduler, SixteenUnconfirmedFramesCallForAStatus) {
    UplinkSchedulerConfig c;
    c.region = RadioRegion::none;
    c.status_interval_s = 1000.0;
    UplinkScheduler s(c);
    ASSERT_EQ(s.poll(0.0, {})->type, FrameType::status);
    for (int i = 1; i <= 16; ++i) {
        s.add_fix(static_cast<std::uint16_t>(i), false, walking_fix(i));  // one track each: one batch each
        s.add_fix(static_cast<std::uint16_t>(i + 100), false, walking_fix(i));
        ASSERT_EQ(s.poll(i, {})->type, FrameType::position_batch);
    }
    EXPECT_EQ(s.frames_unconfirmed(), 16u);
    const auto st = s.poll(20.0, {});
    ASSERT_TRUE(st);
    EXPECT_EQ(st->type, FrameType::status);
    EXPECT_EQ(s.poll(20.1, {})->type, FrameType::position_batch) << "then batches again, not a status per poll";
}

TEST(UplinkScheduler, StatusesTakeAtMostAQuarterOfTheBudget) {
    // SF12: a status every 30 s would need four times the 1 % allowance.
    UplinkScheduler s(eu868(12));
    std::vector<Tx> statuses;
    for (int step = 0; step < 7200 * 10; step += 10) {
        const double now = step * 0.1;
        if (auto f = s.poll(now, {}); f && f->type == FrameType::status) statuses.push_back({now, f->airtime_s});
    }
    EXPECT_LE(worst_window_s(statuses, 3600.0), 9.0 + 1e-9);
    EXPECT_GE(statuses.size(), 8u);
}

}  // namespace
}  // namespace reckon::wire::v1
