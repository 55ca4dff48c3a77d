#include "gateway/store/store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

namespace reckon::gateway {
namespace store_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

namespace fs = std::filesystem;

Fix make_fix(std::uint16_t node, std::uint16_t track, std::uint32_t seq) {
    Fix f;
    f.node_id = node;
    f.track_id = track;
    f.seq = seq;
    f.t_s = 0.5 * seq;
    return f;
}

std::string read_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A second, independent connection: checks what is really in the file, not what the Store
/// believes.
class RawDb {
public:
    explicit RawDb(const fs::path& p) {
        if (sqlite3_open_v2(p.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                            nullptr) != SQLITE_OK) {
            ADD_FAILURE() << "cannot open " << p << ": " << sqlite3_errmsg(db_);
        }
    }
    ~RawDb() { sqlite3_close(db_); }
    RawDb(const RawDb&) = delete;
    RawDb& operator=(const RawDb&) = delete;

    void exec(const std::string& sql) {
        char* err = nullptr;
        if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
            ADD_FAILURE() << sql << ": " << (err != nullptr ? err : "?");
        }
        sqlite3_free(err);
    }
    /// The first column of the first row as text ("" when there is no row).
    std::string text(const std::string& sql) {
        sqlite3_stmt* st = nullptr;
        std::string out;
        if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
            ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db_);
            return out;
        }
        if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0) != nullptr) {
            out = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
        }
        sqlite3_finalize(st);
        return out;
    }

private:
    sqlite3* db_ = nullptr;
};

class StoreTest : public ::testing::Test {
protected:
    void SetUp() override {
        // Random suffix, retried on collision: parallel test runs (ctest -j, several
        // checkouts) must never share a directory.
        std::random_device rd;
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        for (;;) {
            dir_ = fs::temp_directory_path() /
                   ("reckon_store_test_" + std::string(info->name()) + "_" +
                    std::to_string(rd()) + std::to_string(rd()));
            if (fs::create_directory(dir_)) break;
        }
        db_path_ = dir_ / "reckon.db";
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }

    fs::path dir_;
    fs::path db_path_;
};

TEST_F(StoreTest, CreatesSchemaInWalMode) {
    Store store(db_path_);
    RawDb raw(db_path_);
    EXPECT_EQ(raw.text("PRAGMA journal_mode"), "wal");
    EXPECT_EQ(raw.text("PRAGMA user_version"), std::to_string(Store::kSchemaVersion));
    for (const char* table : {"nodes", "tracks", "fixes"}) {
        EXPECT_EQ(raw.text(std::string("SELECT name FROM sqlite_schema WHERE type = 'table' "
                                       "AND name = '") +
                           table + "'"),
                  table);
    }
    EXPECT_EQ(raw.text("SELECT name FROM sqlite_schema WHERE type = 'index' AND "
                       "tbl_name = 'tracks' AND name NOT LIKE 'sqlite_%'"),
              "tracks_by_node");
    EXPECT_EQ(store.fix_count(), 0);
    EXPECT_TRUE(store.nodes().empty());
}

TEST_F(StoreTest, AppendAndReadBackAllFields) {
    Store store(db_path_);
    Fix f = make_fix(7, 3, 42);
    f.t_s = 12.625;
    f.pos_m = {1.5, -2.25, 3.125};
    f.vel_mps = {0.1, -0.2, 0.3};
    // Distinct, non-normalised components so that any mix-up of the (w, x, y, z) order shows.
    f.q_body_to_enu = Eigen::Quaterniond(0.4, 0.5, 0.6, 0.7);
    f.stationary = true;
    f.recording = true;

    const auto stored = store.append(f, 1'700'000'000'123);
    ASSERT_TRUE(stored.has_value());
    EXPECT_GT(stored->track_id, 0);
    EXPECT_EQ(stored->received_ms, 1'700'000'000'123);

    const auto fixes = store.fixes_of_track(stored->track_id);
    ASSERT_EQ(fixes.size(), 1u);
    const StoredFix& s = fixes[0];
    EXPECT_EQ(s.track_id, stored->track_id);
    EXPECT_EQ(s.received_ms, 1'700'000'000'123);
    EXPECT_EQ(s.fix.node_id, 7);
    EXPECT_EQ(s.fix.track_id, 3);
    EXPECT_EQ(s.fix.seq, 42u);
    EXPECT_EQ(s.fix.t_s, 12.625);
    EXPECT_EQ(s.fix.pos_m, f.pos_m);
    EXPECT_EQ(s.fix.vel_mps, f.vel_mps);
    EXPECT_EQ(s.fix.q_body_to_enu.w(), 0.4);
    EXPECT_EQ(s.fix.q_body_to_enu.x(), 0.5);
    EXPECT_EQ(s.fix.q_body_to_enu.y(), 0.6);
    EXPECT_EQ(s.fix.q_body_to_enu.z(), 0.7);
    EXPECT_TRUE(s.fix.stationary);
    EXPECT_TRUE(s.fix.recording);

    const auto node = store.node(7);
    ASSERT_TRUE(node.has_value());
    EXPECT_EQ(node->id, 7);
    EXPECT_EQ(node->first_seen_ms, 1'700'000'000'123);
    EXPECT_EQ(node->last_seen_ms, 1'700'000'000'123);
    EXPECT_EQ(node->current_track_id, stored->track_id);
    EXPECT_TRUE(node->recording);
    EXPECT_EQ(node->fix_count, 1);

    const auto track = store.track(stored->track_id);
    ASSERT_TRUE(track.has_value());
    EXPECT_EQ(track->id, stored->track_id);
    EXPECT_EQ(track->node_id, 7);
    EXPECT_EQ(track->node_track, 3);
    EXPECT_EQ(track->started_ms, 1'700'000'000'123);
    EXPECT_EQ(track->last_ms, 1'700'000'000'123);
    EXPECT_EQ(track->fix_count, 1);
    EXPECT_TRUE(track->recording);

    EXPECT_FALSE(store.node(8).has_value());
    EXPECT_FALSE(store.track(stored->track_id + 1).has_value());
    EXPECT_TRUE(store.fixes_of_track(stored->track_id + 1).empty());
}

TEST_F(StoreTest, LaterFixesUpdateTrackAndNode) {
    Store store(db_path_);
    Fix a = make_fix(1, 0, 0);
    a.recording = true;
    Fix b = make_fix(1, 0, 1);
    b.recording = false;
    const auto sa = store.append(a, 1000);
    const auto sb = store.append(b, 2000);
    ASSERT_TRUE(sa && sb);
    EXPECT_EQ(sa->track_id, sb->track_id);

    const auto track = store.track(sa->track_id);
    ASSERT_TRUE(track.has_value());
    EXPECT_EQ(track->started_ms, 1000);
    EXPECT_EQ(track->last_ms, 2000);
    EXPECT_FALSE(track->recording);
    EXPECT_EQ(track->fix_count, 2);

    const auto node = store.node(1);
    ASSERT_TRUE(node.has_value());
    EXPECT_EQ(node->first_seen_ms, 1000);
    EXPECT_EQ(node->last_seen_ms, 2000);
    EXPECT_FALSE(node->recording);
}

TEST_F(StoreTest, NewTrackWhenNodeTrackChanges) {
    Store store(db_path_);
    const auto a = store.append(make_fix(1, 0, 10), 1000);
    const auto b = store.append(make_fix(1, 0, 11), 1100);
    // Same node, next recording: seq keeps counting, the node-local track number changes.
    const auto c = store.append(make_fix(1, 1, 12), 1200);
    ASSERT_TRUE(a && b && c);
    EXPECT_EQ(a->track_id, b->track_id);
    EXPECT_NE(c->track_id, a->track_id);

    const auto tracks = store.tracks_of_node(1);
    ASSERT_EQ(tracks.size(), 2u);
    EXPECT_LT(tracks[0].id, tracks[1].id);  // ascending id
    EXPECT_EQ(tracks[0].node_track, 0);
    EXPECT_EQ(tracks[0].fix_count, 2);
    EXPECT_EQ(tracks[1].node_track, 1);
    EXPECT_EQ(tracks[1].fix_count, 1);
    EXPECT_EQ(tracks[1].started_ms, 1200);

    const auto node = store.node(1);
    ASSERT_TRUE(node.has_value());
    EXPECT_EQ(node->current_track_id, c->track_id);
    EXPECT_EQ(node->fix_count, 3);
}

TEST_F(StoreTest, BackFilledFixesLandInTheirGap) {
    // Wire v1: a node re-sends the fixes of lost frames later (store-and-forward). They belong
    // to the same track, between the fixes around them, not to a new track.
    Store store(db_path_);
    for (std::uint32_t seq : {100u, 200u, 600u, 700u}) ASSERT_TRUE(store.append(make_fix(1, 0, seq), 1000 + seq));
    Fix late = make_fix(1, 0, 300);
    late.recording = true;  // older than the newest fix: must not rewrite the present
    const auto a = store.append(late, 5000);
    const auto b = store.append(make_fix(1, 0, 400), 5001);
    ASSERT_TRUE(a && b);
    const auto tracks = store.tracks_of_node(1);
    ASSERT_EQ(tracks.size(), 1u);
    EXPECT_EQ(a->track_id, tracks[0].id);
    EXPECT_FALSE(tracks[0].recording);
    EXPECT_FALSE(store.node(1)->recording);
    EXPECT_EQ(tracks[0].last_ms, 5001);
    std::vector<std::uint32_t> seqs;
    for (const auto& f : store.fixes_of_track(tracks[0].id)) seqs.push_back(f.fix.seq);
    EXPECT_EQ(seqs, (std::vector<std::uint32_t>{100, 200, 300, 400, 600, 700}));
}

TEST_F(StoreTest, LateFixesOfAnOlderNodeTrackGoToThatTrack) {
    // A restarted node starts a new node track (t_10ms restarts at 0); fixes of the track
    // before, re-sent after the restart, still go to the old track.
    Store store(db_path_);
    const auto old_track = store.append(make_fix(1, 4, 5000), 1000);
    const auto new_track = store.append(make_fix(1, 5, 0), 2000);
    const auto late = store.append(make_fix(1, 4, 5100), 3000);
    ASSERT_TRUE(old_track && new_track && late);
    EXPECT_NE(old_track->track_id, new_track->track_id);
    EXPECT_EQ(late->track_id, old_track->track_id);
    EXPECT_EQ(store.tracks_of_node(1).size(), 2u);
    EXPECT_EQ(store.node(1)->current_track_id, new_track->track_id);
    // And the old track's seq 5000 is still recognised as a duplicate.
    EXPECT_FALSE(store.append(make_fix(1, 4, 5000), 4000));
}

TEST_F(StoreTest, DuplicateFixIgnoredAndCountedOnce) {
    Store store(db_path_);
    Fix f = make_fix(1, 0, 5);
    f.recording = true;
    ASSERT_TRUE(store.append(f, 1000));
    ASSERT_TRUE(store.append(make_fix(1, 0, 6), 1100));  // recording = false

    // Heard again later: the newest stored seq (6) and an older one (5).
    EXPECT_FALSE(store.append(make_fix(1, 0, 6), 1200).has_value());
    EXPECT_FALSE(store.append(f, 1300).has_value());

    EXPECT_EQ(store.fix_count(), 2);
    EXPECT_EQ(store.tracks_of_node(1).size(), 1u);
    const auto node = store.node(1);
    ASSERT_TRUE(node.has_value());
    EXPECT_EQ(node->fix_count, 2);
    EXPECT_EQ(node->last_seen_ms, 1300);  // the node was heard
    EXPECT_FALSE(node->recording);        // but the stale duplicate did not rewrite its state
    const auto track = store.track(node->current_track_id);
    ASSERT_TRUE(track.has_value());
    EXPECT_EQ(track->last_ms, 1100);
    EXPECT_FALSE(track->recording);
    const auto fixes = store.fixes_of_track(track->id);
    ASSERT_EQ(fixes.size(), 2u);
    EXPECT_EQ(fixes[0].received_ms, 1000);  // the first copy is the one kept
}

TEST_F(StoreTest, TwoNodesKeptApart) {
    Store store(db_path_);
    const auto a0 = store.append(make_fix(1, 0, 0), 1000);
    const auto b0 = store.append(make_fix(2, 0, 0), 1001);  // same track and seq, other node
    const auto a1 = store.append(make_fix(1, 0, 1), 1002);
    const auto b1 = store.append(make_fix(2, 0, 1), 1003);
    const auto b2 = store.append(make_fix(2, 0, 2), 1004);
    ASSERT_TRUE(a0 && b0 && a1 && b1 && b2);
    EXPECT_NE(a0->track_id, b0->track_id);
    EXPECT_EQ(a0->track_id, a1->track_id);
    EXPECT_EQ(b0->track_id, b2->track_id);

    const auto nodes = store.nodes();
    ASSERT_EQ(nodes.size(), 2u);
    EXPECT_EQ(nodes[0].id, 1);
    EXPECT_EQ(nodes[0].fix_count, 2);
    EXPECT_EQ(nodes[0].current_track_id, a0->track_id);
    EXPECT_EQ(nodes[0].last_seen_ms, 1002);
    EXPECT_EQ(nodes[1].id, 2);
    EXPECT_EQ(nodes[1].fix_count, 3);
    EXPECT_EQ(nodes[1].current_track_id, b0->track_id);
    EXPECT_EQ(nodes[1].last_seen_ms, 1004);

    ASSERT_EQ(store.tracks_of_node(1).size(), 1u);
    ASSERT_EQ(store.tracks_of_node(2).size(), 1u);
    EXPECT_TRUE(store.tracks_of_node(3).empty());
    for (const auto& s : store.fixes_of_track(b0->track_id)) EXPECT_EQ(s.fix.node_id, 2);
}

TEST_F(StoreTest, FixesOfTrackAfterSeqAndLimit) {
    Store store(db_path_);
    std::int64_t track = 0;
    // Appended in order with gaps; read back must be ascending seq.
    for (std::uint32_t seq : {0u, 2u, 4u, 6u, 8u, 10u}) {
        const auto s = store.append(make_fix(1, 0, seq), 1000 + seq);
        ASSERT_TRUE(s.has_value());
        track = s->track_id;
    }
    auto seqs = [&](std::int64_t after, std::int64_t limit) {
        std::vector<std::uint32_t> out;
        for (const auto& s : store.fixes_of_track(track, after, limit)) out.push_back(s.fix.seq);
        return out;
    };
    EXPECT_EQ(seqs(-1, 100), (std::vector<std::uint32_t>{0, 2, 4, 6, 8, 10}));
    EXPECT_EQ(seqs(4, 100), (std::vector<std::uint32_t>{6, 8, 10}));  // strictly after
    EXPECT_EQ(seqs(3, 100), (std::vector<std::uint32_t>{4, 6, 8, 10}));
    EXPECT_EQ(seqs(-1, 2), (std::vector<std::uint32_t>{0, 2}));
    EXPECT_EQ(seqs(2, 2), (std::vector<std::uint32_t>{4, 6}));
    EXPECT_TRUE(seqs(10, 100).empty());
    EXPECT_TRUE(seqs(-1, 0).empty());
    EXPECT_TRUE(seqs(-1, -1).empty());  // not SQLite's "negative LIMIT = unlimited"
    EXPECT_EQ(store.fixes_of_track(track).size(), 6u);  // defaults
}

TEST_F(StoreTest, ReopenKeepsDataAndVersion) {
    std::int64_t track = 0;
    {
        Store store(db_path_);
        const auto s = store.append(make_fix(3, 1, 7), 1000);
        ASSERT_TRUE(s.has_value());
        track = s->track_id;
    }
    {
        RawDb raw(db_path_);
        EXPECT_EQ(raw.text("PRAGMA user_version"), std::to_string(Store::kSchemaVersion));
    }
    Store store(db_path_);
    EXPECT_EQ(store.fix_count(), 1);
    const auto node = store.node(3);
    ASSERT_TRUE(node.has_value());
    EXPECT_EQ(node->current_track_id, track);
    // Continues the same track after the gateway restart, and still spots the duplicate.
    EXPECT_FALSE(store.append(make_fix(3, 1, 7), 2000).has_value());
    const auto next = store.append(make_fix(3, 1, 8), 2001);
    ASSERT_TRUE(next.has_value());
    EXPECT_EQ(next->track_id, track);
}

TEST_F(StoreTest, TrackIdsAreNotReusedAcrossReopen) {
    // AUTOINCREMENT: a gateway track id, once handed to a dashboard, never names another track.
    std::int64_t first = 0;
    {
        Store store(db_path_);
        first = store.append(make_fix(1, 0, 0), 1000)->track_id;
    }
    {
        RawDb raw(db_path_);
        raw.exec("DELETE FROM fixes; DELETE FROM tracks;");
    }
    Store store(db_path_);
    const auto s = store.append(make_fix(1, 0, 0), 2000);
    ASSERT_TRUE(s.has_value());
    EXPECT_GT(s->track_id, first);
}

TEST_F(StoreTest, NonDatabaseFileIsRefusedAndLeftAlone) {
    const fs::path text = dir_ / "notes.txt";
    const std::string content =
        "This is not a database.\nIt is a text file somebody pointed the gateway at.\n"
        "It is long enough to span SQLite's 100-byte header and then some, really.\n";
    {
        std::ofstream out(text, std::ios::binary);
        out << content;
    }
    try {
        Store store(text);
        FAIL() << "opening a text file succeeded";
    } catch (const StoreError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(text.string()), std::string::npos) << what;
        EXPECT_NE(what.find("not a database"), std::string::npos) << what;
    }
    EXPECT_EQ(read_bytes(text), content);
    EXPECT_FALSE(fs::exists(text.string() + "-wal"));
    EXPECT_FALSE(fs::exists(text.string() + "-shm"));
}

TEST_F(StoreTest, ShortNonDatabaseFileIsRefused) {
    // Shorter than the SQLite header: must still be refused, not mistaken for an empty file.
    const fs::path text = dir_ / "short.txt";
    {
        std::ofstream out(text, std::ios::binary);
        out << "hi\n";
    }
    EXPECT_THROW(Store{text}, StoreError);
    EXPECT_EQ(read_bytes(text), "hi\n");
}

TEST_F(StoreTest, NewerSchemaIsRefused) {
    {
        RawDb raw(db_path_);
        raw.exec("CREATE TABLE future(x); PRAGMA user_version = 99;");
    }
    const std::string before = read_bytes(db_path_);
    try {
        Store store(db_path_);
        FAIL() << "opened a database from the future";
    } catch (const StoreError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("newer"), std::string::npos) << what;
        EXPECT_NE(what.find(db_path_.string()), std::string::npos) << what;
    }
    // Not even switched to WAL: a newer Reckon's file is not ours to touch.
    EXPECT_EQ(read_bytes(db_path_), before);
    RawDb raw(db_path_);
    EXPECT_EQ(raw.text("PRAGMA user_version"), "99");
    EXPECT_EQ(raw.text("PRAGMA journal_mode"), "delete");
}

TEST_F(StoreTest, MissingDirectoryThrowsNamingThePath) {
    const fs::path p = dir_ / "no" / "such" / "dir" / "reckon.db";
    try {
        Store store(p);
        FAIL() << "opened a file in a missing directory";
    } catch (const StoreError& e) {
        EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
}

TEST_F(StoreTest, FixCount) {
    Store store(db_path_);
    EXPECT_EQ(store.fix_count(), 0);
    ASSERT_TRUE(store.append(make_fix(1, 0, 0), 1));
    ASSERT_TRUE(store.append(make_fix(1, 0, 1), 2));
    ASSERT_TRUE(store.append(make_fix(2, 5, 0), 3));
    ASSERT_TRUE(store.append(make_fix(1, 1, 2), 4));  // new track, still counted
    EXPECT_FALSE(store.append(make_fix(1, 1, 2), 5));  // duplicate, not counted
    EXPECT_EQ(store.fix_count(), 4);
}

TEST_F(StoreTest, NanAndInfinityRoundTrip) {
    // A diverged filter may report NaN; SQLite stores NaN as NULL, which must come back as
    // NaN rather than a plausible-looking 0.
    Store store(db_path_);
    Fix f = make_fix(1, 0, 0);
    f.pos_m = {std::nan(""), 1.0, -HUGE_VAL};
    f.t_s = HUGE_VAL;
    const auto s = store.append(f, 1);
    ASSERT_TRUE(s.has_value());
    const auto fixes = store.fixes_of_track(s->track_id);
    ASSERT_EQ(fixes.size(), 1u);
    EXPECT_TRUE(std::isnan(fixes[0].fix.pos_m.x()));
    EXPECT_EQ(fixes[0].fix.pos_m.y(), 1.0);
    EXPECT_EQ(fixes[0].fix.pos_m.z(), -HUGE_VAL);
    EXPECT_EQ(fixes[0].fix.t_s, HUGE_VAL);
}

TEST_F(StoreTest, ReaderOnAnotherConnectionDoesNotBlockWriter) {
    Store store(db_path_);
    ASSERT_TRUE(store.append(make_fix(1, 0, 0), 1));
    RawDb reader(db_path_);
    reader.exec("BEGIN");
    EXPECT_EQ(reader.text("SELECT count(*) FROM fixes"), "1");  // holds a read snapshot
    ASSERT_TRUE(store.append(make_fix(1, 0, 1), 2));            // would be SQLITE_BUSY without WAL
    EXPECT_EQ(reader.text("SELECT count(*) FROM fixes"), "1");  // snapshot isolation
    reader.exec("COMMIT");
    EXPECT_EQ(reader.text("SELECT count(*) FROM fixes"), "2");
    EXPECT_EQ(store.fix_count(), 2);
}

TEST_F(StoreTest, MoveKeepsTheConnection) {
    Store a(db_path_);
    ASSERT_TRUE(a.append(make_fix(1, 0, 0), 1));
    Store b(std::move(a));
    EXPECT_EQ(b.fix_count(), 1);
    // The moved-from Store fails cleanly instead of touching a closed connection.
    EXPECT_THROW(a.fix_count(), StoreError);  // NOLINT(bugprone-use-after-move)

    Store c(dir_ / "other.db");
    c = std::move(b);  // closes other.db, takes reckon.db
    ASSERT_TRUE(c.append(make_fix(1, 0, 1), 2));
    EXPECT_EQ(c.fix_count(), 2);
    EXPECT_THROW(b.nodes(), StoreError);  // NOLINT(bugprone-use-after-move)
}

TEST_F(StoreTest, BatchStoresFixesAndTheCounterTogether) {
    Store store(db_path_);
    EXPECT_FALSE(store.last_uplink_counter(4));
    std::vector<Fix> fixes = {make_fix(4, 1, 100), make_fix(4, 1, 200), make_fix(4, 1, 300)};
    fixes[2].recording = true;
    BatchResult r = store.accept_batch(4, 70000, fixes, 1000);
    EXPECT_EQ(r.stored.size(), 3u);
    EXPECT_EQ(r.duplicates, 0u);
    EXPECT_EQ(store.last_uplink_counter(4), 70000u);
    EXPECT_TRUE(store.node(4)->recording);
    // Re-sent with one new fix: only that one is stored.
    fixes.push_back(make_fix(4, 1, 400));
    r = store.accept_batch(4, 70001, fixes, 2000);
    ASSERT_EQ(r.stored.size(), 1u);
    EXPECT_EQ(r.stored[0].fix.seq, 400u);
    EXPECT_EQ(r.duplicates, 3u);
    EXPECT_EQ(store.fix_count(), 4);
    EXPECT_EQ(store.last_uplink_counter(4), 70001u);
    EXPECT_EQ(store.node(4)->last_seen_ms, 2000);

    // A fix of another node in the frame is a programming error; nothing is written.
    const std::vector<Fix> mixed = {make_fix(4, 1, 500), make_fix(6, 1, 500)};
    EXPECT_THROW(store.accept_batch(4, 70002, mixed, 3000), std::invalid_argument);
    EXPECT_EQ(store.last_uplink_counter(4), 70001u);
    EXPECT_EQ(store.fix_count(), 4);
}

TEST_F(StoreTest, FramesWithoutFixesMoveTheCounterAndCreateTheNode) {
    Store store(db_path_);
    store.accept_frame(9, 5, 1000, true);
    auto node = store.node(9);
    ASSERT_TRUE(node);
    EXPECT_TRUE(node->recording);
    EXPECT_EQ(node->fix_count, 0);
    EXPECT_EQ(node->current_track_id, 0);
    EXPECT_EQ(store.last_uplink_counter(9), 5u);
    store.accept_frame(9, 6, 2000);  // an ack: no recording state
    EXPECT_TRUE(store.node(9)->recording);
    EXPECT_EQ(store.node(9)->last_seen_ms, 2000);
    store.accept_frame(9, 7, 3000, false);
    EXPECT_FALSE(store.node(9)->recording);
    EXPECT_EQ(store.last_uplink_counter(9), 7u);
}

TEST_F(StoreTest, CountersSurviveReopen) {
    {
        Store store(db_path_);
        store.accept_frame(2, 4'000'000'000u, 1000);
        EXPECT_EQ(store.take_downlink_counter(2), 0u);
        EXPECT_EQ(store.take_downlink_counter(2), 1u);
        EXPECT_EQ(store.take_command_seq(2), 1u);
        EXPECT_EQ(store.take_command_seq(2), 2u);
    }
    Store store(db_path_);
    EXPECT_EQ(store.last_uplink_counter(2), 4'000'000'000u);
    EXPECT_EQ(store.take_downlink_counter(2), 2u);
    EXPECT_EQ(store.last_command_seq(2), 2u);
    store.note_command_seq(2, 1);  // lower: no change
    EXPECT_EQ(store.last_command_seq(2), 2u);
    store.note_command_seq(2, 30);
    EXPECT_EQ(store.take_command_seq(2), 31u);
    // Unknown nodes have no counters to hand out.
    EXPECT_THROW(store.take_downlink_counter(3), StoreError);
    EXPECT_THROW(store.take_command_seq(3), StoreError);
    EXPECT_EQ(store.last_command_seq(3), 0u);
    EXPECT_FALSE(store.last_uplink_counter(3));
}

TEST_F(StoreTest, ExhaustedDownlinkCounterIsRefused) {
    Store store(db_path_);
    store.accept_frame(2, 1, 1000);
    {
        RawDb raw(db_path_);
        raw.exec("UPDATE nodes SET next_downlink_counter = 4294967295 WHERE id = 2");
    }
    EXPECT_EQ(store.take_downlink_counter(2), 4294967295u);
    EXPECT_THROW(store.take_downlink_counter(2), StoreError);
}

TEST_F(StoreTest, SchemaVersion1DatabaseMigratesKeepingEverything) {
    // A database written by the gateway before wire v1 (schema 1, verbatim).
    {
        RawDb raw(db_path_);
        raw.exec(R"sql(
CREATE TABLE nodes (
    id            INTEGER PRIMARY KEY,
    first_seen_ms INTEGER NOT NULL,
    last_seen_ms  INTEGER NOT NULL,
    recording     INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE tracks (
    id         INTEGER PRIMARY KEY AUTOINCREMENT,
    node_id    INTEGER NOT NULL REFERENCES nodes(id),
    node_track INTEGER NOT NULL,
    started_ms INTEGER NOT NULL,
    last_ms    INTEGER NOT NULL,
    recording  INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX tracks_by_node ON tracks(node_id, id);
CREATE TABLE fixes (
    track_id    INTEGER NOT NULL REFERENCES tracks(id),
    seq         INTEGER NOT NULL,
    t_s         REAL,
    x  REAL, y  REAL, z  REAL,
    vx REAL, vy REAL, vz REAL,
    qw REAL, qx REAL, qy REAL, qz REAL,
    stationary  INTEGER NOT NULL,
    recording   INTEGER NOT NULL,
    received_ms INTEGER NOT NULL,
    PRIMARY KEY (track_id, seq)
) WITHOUT ROWID;
INSERT INTO nodes VALUES (1, 100, 900, 1), (2, 150, 950, 0);
INSERT INTO tracks (node_id, node_track, started_ms, last_ms, recording) VALUES (1, 0, 100, 800, 0), (1, 1, 810, 900, 1),
    (2, 0, 150, 950, 0);
INSERT INTO fixes VALUES (1, 0, 0.0, 1, 2, 3, 0, 0, 0, 1, 0, 0, 0, 0, 0, 100),
    (1, 1, 1.0, 1.5, 2, 3, 0.5, 0, 0, 1, 0, 0, 0, 1, 0, 200),
    (2, 0, 0.0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 810),
    (3, 7, 3.5, -4, 5.25, 0, 0, 0, 0, 0.5, 0.5, 0.5, 0.5, 0, 0, 950);
PRAGMA user_version = 1;
)sql");
    }
    Store store(db_path_);
    {
        RawDb raw(db_path_);
        EXPECT_EQ(raw.text("PRAGMA user_version"), std::to_string(Store::kSchemaVersion));
        EXPECT_EQ(raw.text("SELECT count(*) FROM fixes"), "4");
        EXPECT_EQ(raw.text("SELECT group_concat(id) FROM (SELECT id FROM tracks ORDER BY id)"), "1,2,3");
        EXPECT_EQ(raw.text("SELECT coalesce(last_uplink_counter, 'null') || ',' || next_downlink_counter || ','"
                           " || last_command_seq FROM nodes WHERE id = 1"),
                  "null,0,0");
    }
    EXPECT_EQ(store.fix_count(), 4);
    const auto nodes = store.nodes();
    ASSERT_EQ(nodes.size(), 2u);
    EXPECT_EQ(nodes[0].first_seen_ms, 100);
    EXPECT_EQ(nodes[0].last_seen_ms, 900);
    EXPECT_TRUE(nodes[0].recording);
    EXPECT_EQ(nodes[0].current_track_id, 2);
    EXPECT_EQ(nodes[0].fix_count, 3);
    EXPECT_EQ(nodes[1].fix_count, 1);
    const auto fixes = store.fixes_of_track(1);
    ASSERT_EQ(fixes.size(), 2u);
    EXPECT_EQ(fixes[1].fix.pos_m.x(), 1.5);
    EXPECT_EQ(fixes[1].fix.vel_mps.x(), 0.5);
    EXPECT_TRUE(fixes[1].fix.stationary);
    EXPECT_EQ(fixes[1].received_ms, 200);
    const auto t3 = store.fixes_of_track(3);
    ASSERT_EQ(t3.size(), 1u);
    EXPECT_EQ(t3[0].fix.q_body_to_enu.w(), 0.5);
    EXPECT_EQ(t3[0].fix.pos_m.y(), 5.25);

    // Nodes from before v1 have no counter yet (first contact) and number commands from 1.
    EXPECT_FALSE(store.last_uplink_counter(1));
    EXPECT_EQ(store.take_command_seq(1), 1u);
    EXPECT_EQ(store.take_downlink_counter(2), 0u);
    // New fixes of an old node track continue that track.
    const auto more = store.append(make_fix(1, 1, 1), 1000);
    ASSERT_TRUE(more);
    EXPECT_EQ(more->track_id, 2);
}

TEST_F(StoreTest, AFailedMigrationLeavesTheOldSchema) {
    // A schema-1 database that cannot take the new columns (here: one is already there, as a
    // hand-edited file might have it) stays at version 1, untouched.
    {
        RawDb raw(db_path_);
        raw.exec("CREATE TABLE nodes (id INTEGER PRIMARY KEY, first_seen_ms INTEGER NOT NULL, last_seen_ms INTEGER"
                 " NOT NULL, recording INTEGER NOT NULL DEFAULT 0, last_command_seq INTEGER);"
                 "CREATE TABLE tracks (id INTEGER PRIMARY KEY AUTOINCREMENT, node_id INTEGER, node_track INTEGER,"
                 " started_ms INTEGER, last_ms INTEGER, recording INTEGER);"
                 "CREATE TABLE fixes (track_id INTEGER, seq INTEGER);"
                 "INSERT INTO nodes VALUES (1, 1, 2, 0, NULL); PRAGMA user_version = 1;");
    }
    try {
        Store store(db_path_);
        FAIL() << "migrated a database whose nodes table already has last_command_seq";
    } catch (const StoreError& e) {
        EXPECT_NE(std::string(e.what()).find(db_path_.string()), std::string::npos) << e.what();
    }
    RawDb raw(db_path_);
    EXPECT_EQ(raw.text("PRAGMA user_version"), "1");
    EXPECT_EQ(raw.text("SELECT count(*) FROM pragma_table_info('nodes') WHERE name = 'last_uplink_counter'"), "0");
    EXPECT_EQ(raw.text("SELECT count(*) FROM nodes"), "1");
}

}  // namespace store_test
}  // namespace reckon::gateway
