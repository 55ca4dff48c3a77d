// The node's counter file: a crash at any point never makes the node use an uplink counter
// twice; the downlink counter, command seq and track id come back after a restart.
#include "node/node_state.hpp"

#include "tests/node/node_test_util.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

namespace reckon::node {
namespace {

TEST(NodeState, AFreshNodeStartsAtZeroAndReservesAhead) {
    const testing::TempDir dir("reckon-state");
    NodeStateFile s(dir / "sub" / "n.state", 7);
    EXPECT_EQ(s.first_uplink_counter(), 0u);
    EXPECT_EQ(s.uplink_reserved(), NodeStateFile::kReserveAhead);
    EXPECT_FALSE(s.downlink_counter());
    EXPECT_EQ(s.command_seq(), 0u);
    EXPECT_EQ(s.track_id(), 0u);
    EXPECT_TRUE(std::filesystem::exists(dir / "sub" / "n.state"));
}

TEST(NodeState, ACrashAtAnyFrameNeverReusesACounter) {
    const testing::TempDir dir("reckon-state");
    const auto file = dir / "n.state";
    std::set<std::uint32_t> used;
    std::uint32_t highest = 0;
    bool any = false;
    // Runs that die after 0, 1, 63, 64, 65, 127, 128, 129, 200 and 5 frames: no clean shutdown
    // is ever written, each run only does what it does before sealing a frame.
    for (std::uint32_t frames : {0u, 1u, 63u, 64u, 65u, 127u, 128u, 129u, 200u, 5u}) {
        NodeStateFile s(file, 7);
        if (any) {
            EXPECT_GT(s.first_uplink_counter(), highest) << "after a run of " << frames;
        }
        for (std::uint32_t i = 0; i < frames; ++i) {
            const std::uint32_t c = s.first_uplink_counter() + i;
            s.use_uplink_counter(c);
            EXPECT_TRUE(used.insert(c).second) << "counter " << c << " used twice";
            EXPECT_GT(s.uplink_reserved(), c);
            highest = c;
            any = true;
        }
    }
    // At most kReserveAhead counters are skipped per restart.
    NodeStateFile s(file, 7);
    EXPECT_LE(s.first_uplink_counter(), highest + 1 + NodeStateFile::kReserveAhead);
}

TEST(NodeState, CountersSeqAndTrackComeBack) {
    const testing::TempDir dir("reckon-state");
    const auto file = dir / "n.state";
    {
        NodeStateFile s(file, 9);
        s.set_downlink_counter(70000);
        s.set_command(12, true);
        EXPECT_EQ(s.new_track_id(), 1);
        EXPECT_EQ(s.new_track_id(), 2);
    }
    NodeStateFile s(file, 9);
    EXPECT_EQ(s.downlink_counter(), 70000u);
    EXPECT_EQ(s.command_seq(), 12u);
    EXPECT_TRUE(s.command_refused());
    EXPECT_EQ(s.track_id(), 2);
    EXPECT_EQ(s.new_track_id(), 3) << "a restarted node opens a new track";
}

TEST(NodeState, RefusesADamagedFileOrAnotherNodesFile) {
    const testing::TempDir dir("reckon-state");
    const auto file = dir / "n.state";
    { NodeStateFile s(file, 9); }
    try {
        NodeStateFile s(file, 10);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("belongs to node 9"), std::string::npos) << e.what();
    }
    std::ofstream(file) << "{\"format\": \"reckon-node-state\", \"node_id\": 9, \"uplink_counter_";
    try {
        NodeStateFile s(file, 9);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
    }
    std::ofstream(file) << R"({"format": "reckon-node-state", "node_id": 9, "uplink_counter_reserved": -4,
        "downlink_counter": null, "command_seq": 0, "track_id": 0})";
    EXPECT_THROW(NodeStateFile(file, 9), std::runtime_error);
    std::ofstream(file) << R"({"format": "reckon-node-state", "node_id": 9, "uplink_counter_reserved": 4294967296,
        "downlink_counter": null, "command_seq": 0, "track_id": 0})";
    try {
        NodeStateFile s(file, 9);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("used up"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace reckon::node
