// The pure v1 verifier: accepts authentic frames in counter order, and names the reason for
// every other frame (every single-bit flip, every truncation, replays, unknown nodes).
#include "common/wire/v1_verifier.hpp"

#include "wire_test_util.hpp"

#include <gtest/gtest.h>

namespace reckon::wire::v1 {
namespace v1_verifier_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

using testing::test_key;

std::vector<std::uint8_t> status_frame(std::uint32_t counter, std::uint16_t node = 7, AesKey key = test_key()) {
    StatusReport s;
    s.sample_rate_hz = 100;
    s.queue_depth = counter % 100;
    return seal_frame(FrameType::status, node, counter, encode_status(s), key);
}

std::vector<std::uint8_t> batch_frame(std::uint32_t counter, FrameForm form = {}) {
    PositionBatch b;
    b.track_id = 2;
    b.key_time_wrapped = form.wrapped_time;
    for (std::uint32_t k = 0; k < 5; ++k) b.fixes.push_back({70000 + 100 * k, static_cast<std::int32_t>(140 * k), 5, 0, 64, k == 4});
    return seal_frame(FrameType::position_batch, 7, counter, encode_position_batch(b), test_key(), form);
}

KeyTable table_with_node7(std::optional<std::uint32_t> last = std::nullopt) {
    KeyTable t;
    t[7] = {test_key(), last};
    return t;
}

TEST(WireV1Verifier, AcceptsAndAdvancesTheCounter) {
    KeyTable t = table_with_node7();
    const Verdict v = verify_frame(batch_frame(0), Direction::uplink, t);
    ASSERT_TRUE(v.accepted);
    EXPECT_EQ(v.node_id, 7);
    EXPECT_EQ(v.counter, 0u);
    EXPECT_EQ(t[7].last_counter, 0u);
    const auto& b = std::get<PositionBatch>(v.payload);
    EXPECT_EQ(b.fixes.size(), 5u);
    EXPECT_TRUE(b.fixes[4].stationary);
    EXPECT_TRUE(verify_frame(status_frame(5), Direction::uplink, t).accepted);  // lost frames 1..4 are fine
    EXPECT_EQ(t[7].last_counter, 5u);
}

TEST(WireV1Verifier, ShortCounterIsPlacedAboveTheLastAccepted) {
    KeyTable t = table_with_node7(0x12F0u);
    const auto f = batch_frame(0x1301, {true, true});  // on air: 0x01, 17 past the last
    const Verdict v = verify_frame(f, Direction::uplink, t);
    ASSERT_TRUE(v.accepted);
    EXPECT_EQ(v.counter, 0x1301u);
    EXPECT_EQ(t[7].last_counter, 0x1301u);
    const auto& b = std::get<PositionBatch>(v.payload);
    EXPECT_TRUE(b.key_time_wrapped);  // placed by the caller, who knows the track
    EXPECT_EQ(b.fixes[0].t_10ms, 70000u & 0xFFFF);
    // Heard again: a replay, found one 256-round back.
    const Verdict again = verify_frame(f, Direction::uplink, t);
    EXPECT_EQ(again.reason, RejectReason::replay);
    EXPECT_EQ(again.counter, 0x1301u);
    // More than 255 ahead of the last accepted counter a short counter is placed in the wrong
    // round, and the MIC says so (the node never sends it there).
    KeyTable behind = table_with_node7(0x1000u);
    EXPECT_EQ(verify_frame(batch_frame(0x1101, {true, false}), Direction::uplink, behind).reason, RejectReason::mic);
    EXPECT_EQ(behind[7].last_counter, 0x1000u);
    // Without a last accepted counter (a new database) it cannot be placed at all.
    KeyTable fresh = table_with_node7();
    EXPECT_EQ(verify_frame(batch_frame(0x05, {true, false}), Direction::uplink, fresh).reason, RejectReason::mic);
    EXPECT_FALSE(fresh[7].last_counter);
    // Every bit flip of a compact frame is refused, the header's form bits included.
    KeyTable ok = table_with_node7(0x12F0u);
    for (std::size_t bit = 0; bit < f.size() * 8; ++bit) {
        auto flipped = f;
        flipped[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
        EXPECT_FALSE(verify_frame(flipped, Direction::uplink, ok).accepted) << "bit " << bit;
    }
}

TEST(WireV1Verifier, RejectsReplays) {
    KeyTable t = table_with_node7();
    const auto f3 = status_frame(3), f2 = status_frame(2);
    ASSERT_TRUE(verify_frame(f3, Direction::uplink, t).accepted);
    const Verdict again = verify_frame(f3, Direction::uplink, t);
    EXPECT_FALSE(again.accepted);
    EXPECT_EQ(again.reason, RejectReason::replay);
    EXPECT_EQ(again.counter, 3u);
    const Verdict older = verify_frame(f2, Direction::uplink, t);
    EXPECT_EQ(older.reason, RejectReason::replay);
    EXPECT_EQ(t[7].last_counter, 3u);  // unchanged
    EXPECT_EQ(reason_name(older.reason), "replay");
}

TEST(WireV1Verifier, FollowsTheCounterAcrossThe16BitWrap) {
    KeyTable t = table_with_node7(0xFFFEu);
    ASSERT_TRUE(verify_frame(status_frame(0xFFFF), Direction::uplink, t).accepted);
    const Verdict v = verify_frame(status_frame(0x10000), Direction::uplink, t);  // low bits 0000 on air
    ASSERT_TRUE(v.accepted);
    EXPECT_EQ(v.counter, 0x10000u);
    EXPECT_EQ(verify_frame(status_frame(0xFFFF), Direction::uplink, t).reason, RejectReason::replay);
    // A frame from the previous round that was never accepted is still old: its MIC holds only
    // for a counter below the last accepted one.
    EXPECT_EQ(verify_frame(status_frame(0xFFF0), Direction::uplink, t).reason, RejectReason::replay);
    EXPECT_TRUE(verify_frame(status_frame(0x1FFFF), Direction::uplink, t).accepted);  // 65535 frames lost
}

TEST(WireV1Verifier, CounterPersistedAsStateSurvivesARestart) {
    KeyTable before = table_with_node7();
    for (std::uint32_t c = 0; c < 4; ++c) ASSERT_TRUE(verify_frame(status_frame(c), Direction::uplink, before).accepted);
    // A restarted gateway loaded with the persisted counter refuses the old frames.
    KeyTable after = table_with_node7(before[7].last_counter);
    EXPECT_EQ(verify_frame(status_frame(3), Direction::uplink, after).reason, RejectReason::replay);
    EXPECT_TRUE(verify_frame(status_frame(4), Direction::uplink, after).accepted);
}

TEST(WireV1Verifier, EverySingleBitFlipIsRejected) {
    for (const auto& frame : {batch_frame(0x12345), status_frame(0x12345)}) {
        for (std::size_t bit = 0; bit < frame.size() * 8; ++bit) {
            KeyTable t = table_with_node7(0x12000u);
            t[6] = {test_key(), std::nullopt};  // a flip of the id's low bit lands on another known node
            auto bad = frame;
            bad[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
            const Verdict v = verify_frame(bad, Direction::uplink, t);
            EXPECT_FALSE(v.accepted) << "bit " << bit;
            if (bit / 8 >= 4) {
                EXPECT_EQ(v.reason, RejectReason::mic) << "bit " << bit;  // payload and MIC
            }
            EXPECT_EQ(t[7].last_counter, 0x12000u);
            EXPECT_FALSE(t[6].last_counter);
        }
    }
}

TEST(WireV1Verifier, EveryTruncationIsRejected) {
    const auto frame = batch_frame(9);
    for (std::size_t n = 0; n < frame.size(); ++n) {
        KeyTable t = table_with_node7();
        const Verdict v = verify_frame(std::span<const std::uint8_t>(frame.data(), n), Direction::uplink, t);
        EXPECT_FALSE(v.accepted) << n;
        EXPECT_TRUE(v.reason == RejectReason::malformed || v.reason == RejectReason::mic) << n;
        if (n < 8) {
            EXPECT_EQ(v.reason, RejectReason::malformed) << n;
        }
    }
}

TEST(WireV1Verifier, UnknownNodeWrongKeyAndWrongDirection) {
    KeyTable t = table_with_node7();
    EXPECT_EQ(verify_frame(status_frame(1, 8), Direction::uplink, t).reason, RejectReason::unknown_node);
    AesKey other = test_key();
    other[0] ^= 0x80;
    EXPECT_EQ(verify_frame(status_frame(1, 7, other), Direction::uplink, t).reason, RejectReason::mic);
    // A downlink command played back at the gateway as if it were an uplink.
    const auto cmd = seal_frame(FrameType::command, 7, 1, encode_command({1, CommandCode::start_recording, 0}), test_key());
    const Verdict v = verify_frame(cmd, Direction::uplink, t);
    EXPECT_EQ(v.reason, RejectReason::malformed);
    EXPECT_EQ(v.wire_error, WireError::bad_type);
    std::vector<std::uint8_t> v0_fix(44, 0);
    v0_fix[0] = 0x01;
    EXPECT_EQ(verify_frame(v0_fix, Direction::uplink, t).wire_error, WireError::bad_version);
    EXPECT_FALSE(t[7].last_counter);
}

TEST(WireV1Verifier, NodeVerifiesDownlinkCommands) {
    KeyTable node_side;
    node_side[7] = {test_key(), 10u};
    const auto cmd = seal_frame(FrameType::command, 7, 11, encode_command({4, CommandCode::set_estimator, 2}), test_key());
    const Verdict v = verify_frame(cmd, Direction::downlink, node_side);
    ASSERT_TRUE(v.accepted);
    EXPECT_EQ(std::get<NodeCommand>(v.payload), (NodeCommand{4, CommandCode::set_estimator, 2}));
    EXPECT_EQ(verify_frame(cmd, Direction::downlink, node_side).reason, RejectReason::replay);
    // Same counter and bytes but computed for the other direction: the MIC differs.
    EXPECT_NE(compute_mic(test_key(), Direction::uplink, 7, 11, std::span(cmd).first(cmd.size() - 4)),
              compute_mic(test_key(), Direction::downlink, 7, 11, std::span(cmd).first(cmd.size() - 4)));
}

TEST(WireV1Verifier, AuthenticButMalformedPayloadDoesNotAdvance) {
    KeyTable t = table_with_node7();
    const std::vector<std::uint8_t> junk{0x07};  // a status payload cut after its flags
    const auto frame = seal_frame(FrameType::status, 7, 1, junk, test_key());
    const Verdict v = verify_frame(frame, Direction::uplink, t);
    EXPECT_EQ(v.reason, RejectReason::malformed);
    EXPECT_TRUE(v.wire_error);
    EXPECT_FALSE(t[7].last_counter);
}

TEST(WireV1Verifier, FirstContactFindsACounterPastTheFirstRound) {
    // A gateway with a fresh database hears a node that has sent 200 000 frames before.
    KeyTable t = table_with_node7();
    const Verdict v = verify_frame(status_frame(200000), Direction::uplink, t);
    ASSERT_TRUE(v.accepted);
    EXPECT_EQ(v.counter, 200000u);
    EXPECT_EQ(t[7].last_counter, 200000u);
    // Beyond the searched rounds the first frame cannot be placed: it reads as a bad MIC.
    KeyTable far = table_with_node7();
    EXPECT_EQ(verify_frame(status_frame(kFirstContactRounds << 16), Direction::uplink, far).reason, RejectReason::mic);
    EXPECT_FALSE(far[7].last_counter.has_value());
}

TEST(WireV1Verifier, ReceiptsAreDownlinkFrames) {
    KeyTable t = table_with_node7();
    const Receipt r{0x1234, 0x80000001u};
    const auto frame = seal_frame(FrameType::receipt, 7, 3, encode_receipt(r), test_key());
    EXPECT_EQ(frame.size(), 14u);
    EXPECT_EQ(verify_frame(frame, Direction::uplink, t).reason, RejectReason::malformed);
    const Verdict v = verify_frame(frame, Direction::downlink, t);
    ASSERT_TRUE(v.accepted);
    EXPECT_EQ(std::get<Receipt>(v.payload), r);
}

TEST(WireV1Receipt, RoundTripsAndRefusesOtherLengths) {
    const Receipt r{0xBEEF, 0xA5A5F00Fu};
    const auto bytes = encode_receipt(r);
    ASSERT_EQ(bytes.size(), 6u);
    EXPECT_EQ(testing::to_hex(bytes), "efbe0ff0a5a5");
    Receipt back;
    ASSERT_FALSE(decode_receipt(bytes, back));
    EXPECT_EQ(back, r);
    EXPECT_EQ(decode_receipt(std::span(bytes).first(5), back), WireError::too_short);
    auto longer = bytes;
    longer.push_back(0);
    EXPECT_EQ(decode_receipt(longer, back), WireError::too_long);
}

TEST(WireV1Receipt, ShowsTheNewestAndTheBitmapWindow) {
    const Receipt r{100, 0b101u};  // 100 accepted, 99 accepted, 98 not, 97 accepted
    EXPECT_TRUE(r.shows(100, 100));
    EXPECT_TRUE(r.shows(100, 99));
    EXPECT_FALSE(r.shows(100, 98));
    EXPECT_TRUE(r.shows(100, 97));
    EXPECT_FALSE(r.shows(100, 101));
    const Receipt all{100, 0xFFFFFFFFu};
    EXPECT_TRUE(all.shows(100, 68));   // 32 back: the last bit
    EXPECT_FALSE(all.shows(100, 67));  // outside the window
}

TEST(WireV1Receipt, NewestCounterIsPlacedAtOrBelowWhatTheNodeSent) {
    EXPECT_EQ(receipt_newest_counter(0x00012345, 0x2345), 0x00012345u);
    EXPECT_EQ(receipt_newest_counter(0x00012345, 0x2340), 0x00012340u);
    EXPECT_EQ(receipt_newest_counter(0x00012345, 0xFFF0), 0x0000FFF0u);  // from before the wrap
    EXPECT_EQ(receipt_newest_counter(0x00000005, 0x0009), std::nullopt);  // never sent
}

}  // namespace v1_verifier_test
}  // namespace reckon::wire::v1
