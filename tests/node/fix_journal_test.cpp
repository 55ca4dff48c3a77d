// The store-and-forward journal: what it holds survives a restart, a torn last record is cut
// off, the file stays bounded while fixes come and go, and one process holds it at a time.
#include "node/fix_journal.hpp"

#include "tests/node/node_test_util.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace reckon::node {
namespace {

wire::v1::HeldFix fix(std::uint64_t id, std::uint16_t track = 3) {
    wire::v1::HeldFix f;
    f.id = id;
    f.track_id = track;
    f.recording = id % 2 == 0;
    f.fix.t_10ms = static_cast<std::uint32_t>(id * 50);
    f.fix.x_cm = static_cast<std::int32_t>(id) * 7 - 300;
    f.fix.y_cm = -static_cast<std::int32_t>(id % 2000) * 1000000;
    f.fix.z_cm = static_cast<std::int32_t>(id % 13) - 6;
    f.fix.heading = static_cast<std::uint8_t>(id * 3);
    f.fix.stationary = id % 3 == 0;
    return f;
}

bool same(const wire::v1::HeldFix& a, const wire::v1::HeldFix& b) {
    return a.id == b.id && a.track_id == b.track_id && a.recording == b.recording && a.fix == b.fix;
}

TEST(FixJournal, WhatIsHeldSurvivesARestart) {
    const testing::TempDir dir("reckon-journal");
    const auto file = dir / "n.journal";
    {
        FixJournal j(file);
        EXPECT_EQ(j.live(), 0u);
        for (std::uint64_t id = 1; id <= 100; ++id) j.append(fix(id));
        std::vector<std::uint64_t> done;
        for (std::uint64_t id = 1; id <= 40; ++id) done.push_back(id);
        done.push_back(77);
        done.push_back(5000);  // unknown: ignored
        j.settle(done);
        EXPECT_EQ(j.live(), 59u);
        // no sync, no clean close beyond the destructor: the writes are in the file already
    }
    FixJournal j(file);
    const auto held = j.held();
    ASSERT_EQ(held.size(), 59u);
    std::uint64_t expect = 41;
    for (const auto& h : held) {
        if (expect == 77) ++expect;
        EXPECT_TRUE(same(h, fix(expect))) << "fix " << expect;
        ++expect;
    }
    EXPECT_EQ(j.torn_bytes_dropped(), 0u);
}

TEST(FixJournal, ATornLastRecordIsCutOffAndAppendingGoesOn) {
    const testing::TempDir dir("reckon-journal");
    const auto file = dir / "n.journal";
    {
        FixJournal j(file);
        for (std::uint64_t id = 1; id <= 10; ++id) j.append(fix(id));
    }
    const auto size = std::filesystem::file_size(file);
    {
        // A crash in the middle of writing record 11: only part of it reached the disk.
        std::ofstream out(file, std::ios::binary | std::ios::app);
        out.write("\x01\x0b\x00\x00\x00\x00\x00\x00\x00\x03\x00", 11);
    }
    {
        FixJournal j(file);
        EXPECT_EQ(j.live(), 10u);
        EXPECT_EQ(j.torn_bytes_dropped(), 11u);
        EXPECT_EQ(std::filesystem::file_size(file), size);
        j.append(fix(11));
    }
    FixJournal j(file);
    ASSERT_EQ(j.live(), 11u);
    EXPECT_TRUE(same(j.held().back(), fix(11)));
}

TEST(FixJournal, StaysBoundedWhileFixesComeAndGo) {
    const testing::TempDir dir("reckon-journal");
    const auto file = dir / "n.journal";
    FixJournal j(file);
    std::uint64_t max_bytes = 0;
    for (std::uint64_t id = 1; id <= 20000; ++id) {
        j.append(fix(id));
        if (id % 10 == 0 && id > 30) {
            // a receipt confirms ten fixes, thirty stay in flight
            std::vector<std::uint64_t> done;
            for (std::uint64_t k = id - 39; k <= id - 30; ++k) done.push_back(k);
            j.settle(done);
        }
        max_bytes = std::max(max_bytes, j.file_bytes());
    }
    EXPECT_EQ(j.live(), 30u);  // 19971..20000 still in flight
    EXPECT_GT(j.compactions(), 5u);
    // About (2 x live + 1024) records of at most 33 bytes, never the 20000 appended.
    EXPECT_LT(max_bytes, 45000u);
    EXPECT_EQ(std::filesystem::file_size(file), j.file_bytes());
    j.sync();
}

TEST(FixJournal, AfterCompactionARestartStillHasTheLiveFixes) {
    const testing::TempDir dir("reckon-journal");
    const auto file = dir / "n.journal";
    {
        FixJournal j(file);
        for (std::uint64_t id = 1; id <= 3000; ++id) j.append(fix(id));
        std::vector<std::uint64_t> done;
        for (std::uint64_t id = 1; id <= 2990; id += 1) done.push_back(id);
        j.settle(done);
        EXPECT_GE(j.compactions(), 1u);
    }
    FixJournal j(file);
    ASSERT_EQ(j.live(), 10u);
    EXPECT_TRUE(same(j.held().front(), fix(2991)));
}

TEST(FixJournal, RefusesAFileThatIsNotAJournal) {
    const testing::TempDir dir("reckon-journal");
    const auto file = dir / "notes.txt";
    std::ofstream(file) << "shopping list\n";
    try {
        FixJournal j(file);
        FAIL() << "should refuse";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not a reckon-node fix journal"), std::string::npos) << e.what();
    }
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "shopping list") << "left alone";
}

TEST(FixJournal, OneProcessAtATime) {
    const testing::TempDir dir("reckon-journal");
    const auto file = dir / "n.journal";
    FixJournal first(file);
    try {
        FixJournal second(file);
        FAIL() << "a second opener should be refused";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("locked"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace reckon::node
