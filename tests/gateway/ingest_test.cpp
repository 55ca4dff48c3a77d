#include "gateway/ingest.hpp"

#include "test_db.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace reckon::gateway {
namespace ingest_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

namespace v1 = wire::v1;

constexpr std::uint16_t kNode = 5;
const wire::AesKey kKey = {0x10, 0x21, 0x32, 0x43, 0x54, 0x65, 0x76, 0x87, 0x98, 0xa9, 0xba, 0xcb, 0xdc, 0xed, 0xfe, 0x0f};

v1::KeyTable trusted() {
    v1::KeyTable t;
    t[kNode].key = kKey;
    return t;
}

/// A batch of `n` fixes of node track `track`, 1 s apart from `t0_10ms`, walking east.
v1::PositionBatch batch(std::uint16_t track, std::uint32_t t0_10ms, int n, bool recording = false) {
    v1::PositionBatch b;
    b.track_id = track;
    b.recording = recording;
    for (int i = 0; i < n; ++i) {
        v1::WireFix f;
        f.t_10ms = t0_10ms + 100u * static_cast<std::uint32_t>(i);
        f.x_cm = 140 * static_cast<std::int32_t>(f.t_10ms / 100);
        f.y_cm = 20;
        f.heading = 3;
        b.fixes.push_back(f);
    }
    return b;
}

std::vector<std::uint8_t> batch_frame(std::uint32_t counter, const v1::PositionBatch& b, std::uint16_t node = kNode) {
    return v1::seal_frame(v1::FrameType::position_batch, node, counter, v1::encode_position_batch(b), kKey);
}

/// The compact form: 1-byte counter and the key time as its low 16 bits.
std::vector<std::uint8_t> compact_batch_frame(std::uint32_t counter, v1::PositionBatch b) {
    b.key_time_wrapped = true;
    return v1::seal_frame(v1::FrameType::position_batch, kNode, counter, v1::encode_position_batch(b), kKey, {true, true});
}

std::vector<std::uint8_t> status_frame(std::uint32_t counter, bool recording = true) {
    v1::StatusReport s;
    s.battery_percent = 81;
    s.recording = recording;
    s.track_id = 2;
    s.sample_rate_hz = 100;
    s.fix_interval_10ms = 100;
    s.estimator_id = 1;
    s.queue_depth = 12;
    s.radio_errors = 3;
    return v1::seal_frame(v1::FrameType::status, kNode, counter, v1::encode_status(s), kKey);
}

std::vector<std::uint8_t> ack_frame(std::uint32_t counter, std::uint32_t seq, v1::AckResult result = v1::AckResult::done) {
    return v1::seal_frame(v1::FrameType::command_ack, kNode, counter, v1::encode_ack({seq, result}), kKey);
}

/// The node's side of the downlink: what reckon-node's verifier makes of a gateway answer.
struct NodeSide {
    v1::KeyTable table = trusted();
    v1::Verdict open(const std::vector<std::uint8_t>& frame) { return v1::verify_frame(frame, v1::Direction::downlink, table); }
};

class IngestTest : public ::testing::Test {
protected:
    void SetUp() override { reopen(); }
    /// Drops and reopens everything, as a gateway restart does.
    void reopen() {
        ingest.reset();
        commands.reset();
        store.reset();
        store = std::make_unique<Store>(dir.path() / "gw.db");
        commands = std::make_unique<CommandBook>(*store);
        ingest = std::make_unique<Ingest>(*store, *commands, stats, status, trusted());
    }
    IngestResult feed(const std::vector<std::uint8_t>& frame, std::int64_t now_ms = 1000) {
        return ingest->on_frame(frame, now_ms, RadioMeta{-91.5, 7.25});
    }

    testing::TempDir dir;
    IngestStats stats;
    NodeStatusBook status;
    std::unique_ptr<Store> store;
    std::unique_ptr<CommandBook> commands;
    std::unique_ptr<Ingest> ingest;
};

TEST_F(IngestTest, AcceptedBatchStoresEveryFixAndPersistsTheCounter) {
    const auto frame = batch_frame(7, batch(1, 1000, 4, true));
    const IngestResult r = feed(frame, 5000);
    ASSERT_TRUE(r.accepted) << r.rejected;
    EXPECT_EQ(r.node_id, kNode);
    EXPECT_FALSE(r.reason);
    ASSERT_EQ(r.stored.size(), 4u);
    EXPECT_EQ(r.stored[0].fix.node_id, kNode);
    EXPECT_EQ(r.stored[0].fix.seq, 1000u);  // seq = t_10ms
    EXPECT_EQ(r.stored[3].fix.seq, 1300u);
    EXPECT_DOUBLE_EQ(r.stored[1].fix.pos_m.x(), 15.4);
    EXPECT_EQ(r.stored[0].received_ms, 5000);
    EXPECT_FALSE(r.downlink);  // batches are not answered one by one
    EXPECT_EQ(store->fix_count(), 4);
    EXPECT_EQ(store->last_uplink_counter(kNode), 7u);
    EXPECT_TRUE(store->node(kNode)->recording);
    EXPECT_EQ(stats.frames_received, 1u);
    EXPECT_EQ(stats.frames_rejected, 0u);
    EXPECT_EQ(stats.payload_bytes, frame.size());
    ASSERT_NE(status.find(kNode), nullptr);
    EXPECT_EQ(status.find(kNode)->rssi_dbm, -91.5);
    EXPECT_EQ(status.find(kNode)->heard_ms, 5000);
}

TEST_F(IngestTest, CompactBatchIsPlacedByTheTracksNewestStoredFix) {
    // An hour into the run: 360000 ticks, whose low 16 bits say 0x7e40 (= 32320) only.
    ASSERT_TRUE(feed(batch_frame(40, batch(2, 359000, 5))).accepted);  // ... up to 359400
    const auto compact = compact_batch_frame(41, batch(2, 360000, 3));
    EXPECT_EQ(compact.size(), 1 + 1 + 1 + 4 + v1::encode_position_batch([] {
                                  auto b = batch(2, 360000, 3);
                                  b.key_time_wrapped = true;
                                  return b;
                              }()).size());
    const IngestResult r = feed(compact);
    ASSERT_TRUE(r.accepted) << r.rejected;
    ASSERT_EQ(r.stored.size(), 3u);
    EXPECT_EQ(r.stored[0].fix.seq, 360000u);
    EXPECT_EQ(r.stored[2].fix.seq, 360200u);
    EXPECT_DOUBLE_EQ(r.stored[0].fix.t_s, 3600.0);
    EXPECT_EQ(store->last_uplink_counter(kNode), 41u);
    // The same frame again is a replay (found a 256-round back), and nothing is stored twice.
    const IngestResult again = feed(compact);
    EXPECT_EQ(again.reason, v1::RejectReason::replay);
    EXPECT_TRUE(again.duplicate_frame);
    EXPECT_EQ(store->fix_count(), 8);
}

TEST_F(IngestTest, CompactBatchWithoutAStoredFixOfItsTrackIsRefusedAndLeavesTheCounter) {
    ASSERT_TRUE(feed(batch_frame(40, batch(2, 359000, 1))).accepted);
    // Track 3 has nothing stored here (this database lost it, say): the time cannot be placed.
    const IngestResult r = feed(compact_batch_frame(41, batch(3, 360000, 2)));
    EXPECT_FALSE(r.accepted);
    ASSERT_TRUE(r.reason);
    EXPECT_EQ(*r.reason, v1::RejectReason::malformed);
    EXPECT_NE(r.rejected.find("node track 3"), std::string::npos) << r.rejected;
    EXPECT_EQ(stats.rejected(v1::RejectReason::malformed), 1u);
    EXPECT_EQ(store->last_uplink_counter(kNode), 40u) << "not received: the receipt shows it missing";
    EXPECT_EQ(store->fix_count(), 1);
    // The node sends those fixes again in the long form, under a new counter, and they land.
    const IngestResult again = feed(batch_frame(42, batch(3, 360000, 2)));
    ASSERT_TRUE(again.accepted) << again.rejected;
    EXPECT_EQ(again.stored.size(), 2u);
    // The status's receipt shows 40 and 42, not 41.
    const IngestResult st = feed(status_frame(43));
    ASSERT_TRUE(st.downlink);
    NodeSide node;
    const v1::Verdict receipt = node.open(*st.downlink);
    ASSERT_TRUE(receipt.accepted);
    const auto& rc = std::get<v1::Receipt>(receipt.payload);
    EXPECT_TRUE(rc.shows(43, 42));
    EXPECT_FALSE(rc.shows(43, 41));
    EXPECT_TRUE(rc.shows(43, 40));
}

TEST_F(IngestTest, EachRejectReasonIsCountedAndNothingStored) {
    ASSERT_TRUE(feed(batch_frame(10, batch(1, 0, 1))).accepted);
    std::uint64_t bytes = stats.payload_bytes;
    auto count = [&](const std::vector<std::uint8_t>& frame, v1::RejectReason want) {
        const IngestResult r = feed(frame);
        EXPECT_FALSE(r.accepted);
        ASSERT_TRUE(r.reason);
        EXPECT_EQ(*r.reason, want) << r.rejected;
        EXPECT_EQ(r.rejected.rfind(std::string(v1::reason_name(want)), 0), 0u) << r.rejected;
        EXPECT_TRUE(r.stored.empty());
        EXPECT_FALSE(r.downlink);
        bytes += frame.size();
    };

    auto forged = batch_frame(11, batch(1, 100, 1));
    forged[forged.size() - 1] ^= 0x01;  // MIC
    count(forged, v1::RejectReason::mic);
    auto tampered = batch_frame(11, batch(1, 100, 1));
    tampered[5] ^= 0x40;  // payload, MIC left as it was
    count(tampered, v1::RejectReason::mic);
    count(batch_frame(1, batch(1, 100, 1), 9), v1::RejectReason::unknown_node);
    count(batch_frame(9, batch(1, 100, 1)), v1::RejectReason::replay);  // authentic, old counter
    count({0xde, 0xad, 0xbe, 0xef}, v1::RejectReason::malformed);
    count({}, v1::RejectReason::malformed);
    // A downlink type sent up, and an authentic frame whose payload does not decode.
    count(v1::seal_frame(v1::FrameType::receipt, kNode, 12, v1::encode_receipt({12, 0}), kKey),
          v1::RejectReason::malformed);
    const std::uint8_t cut[] = {0x00};
    count(v1::seal_frame(v1::FrameType::position_batch, kNode, 13, cut, kKey), v1::RejectReason::malformed);

    EXPECT_EQ(stats.rejected(v1::RejectReason::mic), 2u);
    EXPECT_EQ(stats.rejected(v1::RejectReason::unknown_node), 1u);
    EXPECT_EQ(stats.rejected(v1::RejectReason::replay), 1u);
    EXPECT_EQ(stats.rejected(v1::RejectReason::malformed), 4u);
    EXPECT_EQ(stats.frames_rejected, 8u);
    EXPECT_EQ(stats.frames_received, 9u);
    EXPECT_EQ(stats.payload_bytes, bytes);  // every frame's bytes, accepted or not
    EXPECT_EQ(stats.duplicate_frames, 0u);  // none of them was a frame heard twice
    EXPECT_EQ(store->fix_count(), 1);
    // Rejected frames never moved the counter: the next authentic one is accepted.
    EXPECT_EQ(store->last_uplink_counter(kNode), 10u);
    EXPECT_TRUE(feed(batch_frame(11, batch(1, 100, 1))).accepted);
}

TEST_F(IngestTest, SameFrameHeardTwiceIsAReplayAndADuplicateFrame) {
    const auto frame = batch_frame(3, batch(1, 0, 5));
    ASSERT_TRUE(feed(frame).accepted);
    const IngestResult again = feed(frame);
    EXPECT_FALSE(again.accepted);
    EXPECT_EQ(again.reason, v1::RejectReason::replay);
    EXPECT_TRUE(again.duplicate_frame);
    EXPECT_EQ(stats.rejected(v1::RejectReason::replay), 1u);
    EXPECT_EQ(stats.duplicate_frames, 1u);
    EXPECT_EQ(store->fix_count(), 5);

    // An authentic frame with an old counter but other bytes (a recording played back, or a
    // node that lost its counter) is a replay, not a duplicate.
    const IngestResult old = feed(batch_frame(2, batch(1, 900, 1)));
    EXPECT_EQ(old.reason, v1::RejectReason::replay);
    EXPECT_FALSE(old.duplicate_frame);
    EXPECT_EQ(stats.rejected(v1::RejectReason::replay), 2u);
    EXPECT_EQ(stats.duplicate_frames, 1u);
}

TEST_F(IngestTest, ReSentFixesInANewFrameAreDuplicatesAndBackFillTheirGap) {
    ASSERT_TRUE(feed(batch_frame(1, batch(1, 0, 3))).accepted);      // t 0, 1, 2 s
    ASSERT_TRUE(feed(batch_frame(3, batch(1, 600, 3))).accepted);    // t 6, 7, 8 s (frame 2 lost)
    // Store-and-forward: the node re-sends the lost fixes (t 3..5 s) and, overlapping, t 2 s.
    const IngestResult r = feed(batch_frame(4, batch(1, 200, 4)));
    ASSERT_TRUE(r.accepted);
    EXPECT_EQ(r.stored.size(), 3u);
    EXPECT_EQ(stats.duplicates, 1u);
    const auto tracks = store->tracks_of_node(kNode);
    ASSERT_EQ(tracks.size(), 1u);  // the gap is filled, not a new track
    const auto fixes = store->fixes_of_track(tracks[0].id);
    ASSERT_EQ(fixes.size(), 9u);
    for (std::size_t i = 0; i < fixes.size(); ++i) EXPECT_EQ(fixes[i].fix.seq, 100 * i);
}

TEST_F(IngestTest, CountersSurviveAGatewayRestart) {
    NodeSide node;
    ASSERT_TRUE(feed(batch_frame(41, batch(1, 0, 1))).accepted);
    const IngestResult s = feed(status_frame(42));
    ASSERT_TRUE(s.downlink);
    ASSERT_TRUE(node.open(*s.downlink).accepted);

    reopen();
    EXPECT_EQ(ingest->keys().at(kNode).last_counter, 42u);
    const IngestResult replayed = feed(status_frame(42));
    EXPECT_EQ(replayed.reason, v1::RejectReason::replay);
    EXPECT_FALSE(replayed.duplicate_frame);  // the frames seen before the restart are forgotten
    const IngestResult next = feed(status_frame(43));
    ASSERT_TRUE(next.accepted);
    ASSERT_TRUE(next.downlink);
    // The node accepts the answer: the downlink counter went on from the one before the restart.
    const v1::Verdict v = node.open(*next.downlink);
    ASSERT_TRUE(v.accepted) << v1::reason_name(v.reason);
    EXPECT_EQ(v.counter, 1u);
    // The receipt knows only what was accepted since the restart.
    const auto& receipt = std::get<v1::Receipt>(v.payload);
    EXPECT_EQ(receipt.newest_counter_low, 43);
    EXPECT_EQ(receipt.earlier, 0u);
}

TEST_F(IngestTest, DownlinkIsTheWaitingCommandElseAReceiptForStatusAndAckElseNothing) {
    NodeSide node;
    // Nothing waiting: a batch gets nothing, a status a receipt.
    EXPECT_FALSE(feed(batch_frame(1, batch(1, 0, 1))).downlink);
    IngestResult r = feed(status_frame(2));
    ASSERT_TRUE(r.downlink);
    EXPECT_EQ(r.downlink_type, v1::FrameType::receipt);
    v1::Verdict v = node.open(*r.downlink);
    ASSERT_TRUE(v.accepted);
    EXPECT_EQ(v.type, v1::FrameType::receipt);
    EXPECT_EQ(std::get<v1::Receipt>(v.payload), (v1::Receipt{2, 0b1}));

    // A command waits: it answers every uplink, the same seq until acked.
    const auto& e = commands->issue(kNode, v1::CommandCode::set_fix_interval, 50, 3000);
    const std::uint32_t seq = e.command.seq;
    for (std::uint32_t c : {3u, 4u}) {
        r = c == 3 ? feed(batch_frame(c, batch(1, 100, 1))) : feed(status_frame(c));
        ASSERT_TRUE(r.downlink) << c;
        EXPECT_EQ(r.downlink_type, v1::FrameType::command);
        v = node.open(*r.downlink);
        ASSERT_TRUE(v.accepted) << c;
        EXPECT_EQ(std::get<v1::NodeCommand>(v.payload), (v1::NodeCommand{seq, v1::CommandCode::set_fix_interval, 50}));
    }
    // An ack of another seq changes nothing: the command goes down again.
    r = feed(ack_frame(5, seq + 7));
    ASSERT_TRUE(r.downlink);
    EXPECT_EQ(r.downlink_type, v1::FrameType::command);
    ASSERT_TRUE(node.open(*r.downlink).accepted);
    // Its ack: acked, and the ack is answered with a receipt.
    r = feed(ack_frame(6, seq));
    EXPECT_EQ(commands->entry(kNode)->state, CommandBook::State::acked);
    EXPECT_EQ(commands->entry(kNode)->acked_ms, 1000);
    ASSERT_TRUE(r.downlink);
    EXPECT_EQ(r.downlink_type, v1::FrameType::receipt);
    ASSERT_TRUE(node.open(*r.downlink).accepted);
    EXPECT_FALSE(feed(batch_frame(7, batch(1, 200, 1))).downlink);

    // A refused command is no longer sent either.
    const std::uint32_t seq2 = commands->issue(kNode, v1::CommandCode::set_estimator, 999, 4000).command.seq;
    EXPECT_GT(seq2, seq);
    r = feed(ack_frame(8, seq2, v1::AckResult::refused));
    EXPECT_EQ(commands->entry(kNode)->state, CommandBook::State::refused);
    EXPECT_EQ(r.downlink_type, v1::FrameType::receipt);
    EXPECT_FALSE(feed(batch_frame(9, batch(1, 300, 1))).downlink);
}

TEST_F(IngestTest, ReceiptShowsWhichFramesArrivedAfterLosses) {
    // Accepted: 1, 2, 3, 6 and the status 8; lost on air: 4, 5, 7.
    for (std::uint32_t c : {1u, 2u, 3u, 6u}) ASSERT_TRUE(feed(batch_frame(c, batch(1, 100 * c, 1))).accepted);
    const IngestResult r = feed(status_frame(8));
    ASSERT_TRUE(r.downlink);
    NodeSide node;
    const v1::Verdict v = node.open(*r.downlink);
    ASSERT_TRUE(v.accepted);
    const auto receipt = std::get<v1::Receipt>(v.payload);
    EXPECT_EQ(receipt.newest_counter_low, 8);
    // bit i: counter 8 - 1 - i. 6 -> bit 1, 3 -> bit 4, 2 -> bit 5, 1 -> bit 6.
    EXPECT_EQ(receipt.earlier, (1u << 1) | (1u << 4) | (1u << 5) | (1u << 6));
    for (std::uint32_t c = 1; c <= 8; ++c) {
        const bool arrived = c != 4 && c != 5 && c != 7;
        EXPECT_EQ(receipt.shows(8, c), arrived) << c;
    }
}

TEST_F(IngestTest, StatusIsKeptAndSetsTheNodesRecordingState) {
    ASSERT_TRUE(feed(batch_frame(1, batch(1, 0, 1, false))).accepted);
    EXPECT_FALSE(store->node(kNode)->recording);
    ASSERT_TRUE(feed(status_frame(2, true), 7000).accepted);
    EXPECT_TRUE(store->node(kNode)->recording);
    EXPECT_EQ(store->node(kNode)->last_seen_ms, 7000);
    const NodeStatus* s = status.find(kNode);
    ASSERT_NE(s, nullptr);
    ASSERT_TRUE(s->report);
    EXPECT_EQ(s->report->battery_percent, 81);
    EXPECT_EQ(s->report->queue_depth, 12u);
    EXPECT_EQ(s->report_ms, 7000);
}

TEST_F(IngestTest, AStatusFromANewNodeCreatesIt) {
    ASSERT_TRUE(feed(status_frame(1)).accepted);
    const auto node = store->node(kNode);
    ASSERT_TRUE(node);
    EXPECT_EQ(node->fix_count, 0);
    EXPECT_EQ(node->current_track_id, 0);
}

TEST_F(IngestTest, ForgedFirstContactsAreThrottledAndTheGenuineFirstFrameStillVerifies) {
    // The default limiter: 4 searches at once for a node not yet heard, then 2 a second.
    for (std::uint32_t i = 0; i < 10; ++i) {
        auto forged = status_frame(70000 + i);
        forged.back() ^= 0x01;
        const IngestResult r = feed(forged, 1000);
        EXPECT_EQ(r.reason, v1::RejectReason::mic);
        EXPECT_EQ(r.rejected.find("throttled") != std::string::npos, i >= 4) << i << ": " << r.rejected;
    }
    EXPECT_EQ(stats.first_contact_throttled.load(), 6u);
    EXPECT_EQ(stats.rejected(v1::RejectReason::mic), 10u);
    // A node that has sent 70 000 frames before needs a search: throttled now, found half a
    // second later when the bucket has refilled one.
    EXPECT_TRUE(feed(status_frame(70100), 1000).rejected.find("throttled") != std::string::npos);
    ASSERT_TRUE(feed(status_frame(70101), 1500).accepted);
    EXPECT_EQ(store->last_uplink_counter(kNode), 70101u);
    EXPECT_EQ(stats.first_contact_throttled.load(), 7u);
}

TEST_F(IngestTest, ANewNodesFirstFrameIsNeverThrottled) {
    for (std::uint32_t i = 0; i < 10; ++i) {
        auto forged = status_frame(i);
        forged.back() ^= 0x01;
        (void)feed(forged, 1000);
    }
    ASSERT_TRUE(feed(status_frame(11), 1000).accepted);  // in the first round: one MIC, no search
}

TEST(IngestWithoutKeys, EveryFrameIsUnknownNode) {
    testing::TempDir dir;
    Store store(dir.path() / "gw.db");
    CommandBook commands(store);
    IngestStats stats;
    NodeStatusBook status;
    Ingest ingest(store, commands, stats, status, {});
    const IngestResult r = ingest.on_frame(batch_frame(1, batch(1, 0, 1)), 1);
    EXPECT_EQ(r.reason, v1::RejectReason::unknown_node);
    EXPECT_EQ(stats.rejected(v1::RejectReason::unknown_node), 1u);
    EXPECT_EQ(store.fix_count(), 0);
    EXPECT_TRUE(store.nodes().empty());
}

}  // namespace ingest_test
}  // namespace reckon::gateway
