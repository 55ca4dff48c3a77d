// What `serve --db` does with each kind of file (gateway/store/database_file.hpp): a missing or
// empty file becomes a new database, a Reckon database is opened and migrated, anything else is
// refused and left byte for byte as it was, with no side file (-wal, -shm, -journal) created.
#include "gateway/store/database_file.hpp"
#include "gateway/store/store.hpp"

#include "test_db.hpp"

#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <sqlite3.h>

#include <sys/resource.h>
#include <unistd.h>

#include <csignal>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

namespace reckon::gateway {
namespace {

namespace fs = std::filesystem;
using Kind = DatabaseFileKind::Kind;

std::string read_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::string& bytes) {
    std::ofstream out(p, std::ios::binary);
    out << bytes;
}

std::string sha256_hex(const fs::path& p) {
    const std::string bytes = read_bytes(p);
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_Digest(bytes.data(), bytes.size(), digest, &n, EVP_sha256(), nullptr);
    static constexpr char kHex[] = "0123456789abcdef";
    std::string hex;
    for (unsigned int i = 0; i < n; ++i) {
        hex += kHex[digest[i] >> 4];
        hex += kHex[digest[i] & 15];
    }
    return hex;
}

/// The names in a directory: a refused file must not gain a -wal, -shm or -journal companion,
/// nor the directory a temporary database.
std::set<std::string> listing(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

/// Runs SQL on a connection of its own, closed (and so checkpointed) at the end.
void sqlite_exec(const fs::path& p, const std::string& sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
    char* err = nullptr;
    EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << sql << ": " << (err ? err : "");
    sqlite3_free(err);
    sqlite3_close(db);
}

std::string sqlite_text(const fs::path& p, const std::string& sql) {
    sqlite3* db = nullptr;
    std::string out;
    if (sqlite3_open_v2(p.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
        sqlite3_stmt* st = nullptr;
        if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW &&
            sqlite3_column_text(st, 0) != nullptr) {
            out = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
        }
        sqlite3_finalize(st);
    }
    sqlite3_close(db);
    return out;
}

// Reckon's schema 2 tables, as an older gateway (no application id) wrote them, minus details.
constexpr const char* kReckonTables =
    "CREATE TABLE nodes (id INTEGER PRIMARY KEY, first_seen_ms INTEGER NOT NULL, last_seen_ms INTEGER NOT NULL,"
    " recording INTEGER NOT NULL DEFAULT 0, last_uplink_counter INTEGER,"
    " next_downlink_counter INTEGER NOT NULL DEFAULT 0, last_command_seq INTEGER NOT NULL DEFAULT 0);"
    "CREATE TABLE tracks (id INTEGER PRIMARY KEY AUTOINCREMENT, node_id INTEGER NOT NULL REFERENCES nodes(id),"
    " node_track INTEGER NOT NULL, started_ms INTEGER NOT NULL, last_ms INTEGER NOT NULL,"
    " recording INTEGER NOT NULL DEFAULT 0);"
    "CREATE INDEX tracks_by_node ON tracks(node_id, id);"
    "CREATE TABLE fixes (track_id INTEGER NOT NULL REFERENCES tracks(id), seq INTEGER NOT NULL, t_s REAL,"
    " x REAL, y REAL, z REAL, vx REAL, vy REAL, vz REAL, qw REAL, qx REAL, qy REAL, qz REAL,"
    " stationary INTEGER NOT NULL, recording INTEGER NOT NULL, received_ms INTEGER NOT NULL,"
    " PRIMARY KEY (track_id, seq)) WITHOUT ROWID;";

class DatabaseFileTest : public ::testing::Test {
protected:
    fs::path path(const std::string& name) const { return dir.path() / name; }

    /// Store(file) must throw a StoreError naming the file and saying `what`, and leave the file
    /// and the directory exactly as they were.
    void expect_refused_unchanged(const fs::path& file, const std::string& what) {
        const bool is_file = fs::is_regular_file(file);
        const std::string before = is_file ? sha256_hex(file) : "";
        const auto names = listing(dir.path());
        const DatabaseFileKind k = inspect_database_file(file);
        EXPECT_EQ(k.kind, Kind::refused) << k.reason;
        EXPECT_NE(k.reason.find(what), std::string::npos) << k.reason;
        try {
            Store store(file);
            ADD_FAILURE() << "Store opened " << file;
        } catch (const StoreError& e) {
            const std::string message = e.what();
            EXPECT_NE(message.find(file.string()), std::string::npos) << message;
            EXPECT_NE(message.find(what), std::string::npos) << message;
            EXPECT_NE(message.find("left as it was"), std::string::npos) << message;
        }
        if (is_file) {
            EXPECT_EQ(sha256_hex(file), before) << "the refused file's bytes changed";
        }
        EXPECT_EQ(listing(dir.path()), names) << "files appeared or vanished beside the refused file";
    }

    testing::TempDir dir;
};

TEST_F(DatabaseFileTest, AMissingFileIsCreatedCompleteWithOurApplicationId) {
    const fs::path db = path("gw.db");
    EXPECT_EQ(inspect_database_file(db).kind, Kind::missing);
    {
        Store store(db);
        EXPECT_EQ(store.fix_count(), 0);
    }
    // Nothing else is left in the directory: the temporary database was moved into place.
    EXPECT_EQ(listing(dir.path()), std::set<std::string>{"gw.db"});
    EXPECT_EQ(sqlite_text(db, "PRAGMA application_id"), std::to_string(kReckonApplicationId));
    EXPECT_EQ(sqlite_text(db, "PRAGMA user_version"), std::to_string(Store::kSchemaVersion));
    EXPECT_EQ(sqlite_text(db, "PRAGMA journal_mode"), "wal");
    const DatabaseFileKind k = inspect_database_file(db);
    EXPECT_EQ(k.kind, Kind::reckon) << k.reason;
    EXPECT_EQ(k.schema_version, Store::kSchemaVersion);
}

TEST_F(DatabaseFileTest, AnEmptyFileBecomesADatabaseInPlace) {
    const fs::path db = path("gw.db");
    write_bytes(db, "");
    fs::permissions(db, fs::perms(0640));
    EXPECT_EQ(inspect_database_file(db).kind, Kind::empty);
    { Store store(db); }
    EXPECT_EQ(sqlite_text(db, "PRAGMA user_version"), std::to_string(Store::kSchemaVersion));
    // The same file, not a replacement: its mode (as an administrator set it) is kept.
    EXPECT_EQ(fs::status(db).permissions() & fs::perms::mask, fs::perms(0640));
}

TEST_F(DatabaseFileTest, AVersion2DatabaseWithoutApplicationIdIsOursAndGetsIt) {
    const fs::path db = path("old.db");
    sqlite_exec(db, std::string("PRAGMA journal_mode=WAL;") + kReckonTables +
                        "INSERT INTO nodes (id, first_seen_ms, last_seen_ms) VALUES (5, 1, 2); PRAGMA user_version=2;");
    const DatabaseFileKind k = inspect_database_file(db);
    EXPECT_EQ(k.kind, Kind::reckon) << k.reason;
    EXPECT_EQ(k.application_id, 0);
    {
        Store store(db);
        ASSERT_TRUE(store.node(5));
    }
    EXPECT_EQ(sqlite_text(db, "PRAGMA application_id"), std::to_string(kReckonApplicationId));
}

TEST_F(DatabaseFileTest, AReckonDatabaseWhoseLogWasNotCheckpointedIsRecognisedThroughIt) {
    // A gateway killed with -9 leaves its newest pages in the -wal: the main file's own header
    // may still say "no tables", and only the log says what the database holds.
    const fs::path live = path("live.db");
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(live.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, (std::string("PRAGMA journal_mode=WAL;") + kReckonTables +
                                "INSERT INTO nodes (id, first_seen_ms, last_seen_ms) VALUES (9, 1, 2);"
                                "PRAGMA user_version=2;")
                                   .c_str(),
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    const fs::path crashed = path("crashed.db");
    for (const char* suffix : {"", "-wal", "-shm"}) {
        fs::copy_file(live.string() + suffix, crashed.string() + suffix);
    }
    sqlite3_close(db);
    const DatabaseFileKind k = inspect_database_file(crashed);
    EXPECT_EQ(k.kind, Kind::reckon) << k.reason;
    EXPECT_EQ(k.schema_version, 2);
    Store store(crashed);
    EXPECT_TRUE(store.node(9));
}

TEST_F(DatabaseFileTest, ATextFileIsRefusedUnchanged) {
    const fs::path file = path("notes.txt");
    std::string text;
    for (int i = 0; i < 50; ++i) text += "line " + std::to_string(i) + " of somebody's notes, not a database\n";
    write_bytes(file, text);
    expect_refused_unchanged(file, "not a database");
}

TEST_F(DatabaseFileTest, AFileShorterThanTheHeaderIsRefusedUnchanged) {
    const fs::path file = path("short.db");
    write_bytes(file, std::string("SQLite format 3\0", 16));  // the magic alone, no header
    expect_refused_unchanged(file, "not a database");
}

TEST_F(DatabaseFileTest, AForeignSqliteDatabaseIsRefusedUnchanged) {
    // Before: the gateway added its tables to it, switched it to WAL and set user_version 2.
    const fs::path file = path("other.db");
    sqlite_exec(file, "CREATE TABLE invoices (id INTEGER PRIMARY KEY, amount REAL); INSERT INTO invoices VALUES (1, 9.5);");
    expect_refused_unchanged(file, "another program's database");
    EXPECT_NE(inspect_database_file(file).reason.find("'invoices'"), std::string::npos);
    EXPECT_EQ(sqlite_text(file, "PRAGMA journal_mode"), "delete");
}

TEST_F(DatabaseFileTest, AForeignDatabaseWithATableNamedNodesIsRefusedWithItsHeaderUnchanged) {
    // Before: refused when CREATE TABLE nodes failed, but only after its header had been
    // switched to WAL.
    const fs::path file = path("graph.db");
    sqlite_exec(file, "CREATE TABLE nodes (name TEXT); CREATE TABLE edges (a TEXT, b TEXT);");
    expect_refused_unchanged(file, "another program's database");
}

TEST_F(DatabaseFileTest, AForeignDatabaseInWalModeIsRefusedWithoutSideFiles) {
    const fs::path file = path("wal.db");
    sqlite_exec(file, "PRAGMA journal_mode=WAL; CREATE TABLE t (x); INSERT INTO t VALUES (1), (2);");
    ASSERT_FALSE(fs::exists(file.string() + "-wal"));  // closed cleanly, log checkpointed away
    expect_refused_unchanged(file, "another program's database");
}

TEST_F(DatabaseFileTest, AForeignDatabaseWithAnotherApplicationIdIsRefusedEvenWithOurTableNames) {
    const fs::path file = path("lookalike.db");
    sqlite_exec(file, std::string(kReckonTables) + "PRAGMA user_version=2; PRAGMA application_id=1234;");
    expect_refused_unchanged(file, "another application's SQLite database");
}

TEST_F(DatabaseFileTest, ADatabaseWithAVersionButNoReckonTablesIsRefused) {
    const fs::path file = path("versioned.db");
    sqlite_exec(file, "CREATE TABLE settings (k TEXT, v TEXT); PRAGMA user_version=1;");
    expect_refused_unchanged(file, "no table 'fixes'");
}

TEST_F(DatabaseFileTest, ANewerReckonDatabaseInWalModeIsRefusedUnchanged) {
    const fs::path file = path("future.db");
    sqlite_exec(file, std::string("PRAGMA journal_mode=WAL;") + kReckonTables +
                          "CREATE TABLE gadgets (x); PRAGMA user_version=3; PRAGMA application_id=" +
                          std::to_string(kReckonApplicationId) + ";");
    expect_refused_unchanged(file, "newer");
}

TEST_F(DatabaseFileTest, AForeignDatabaseWhoseTablesAreOnlyInItsLogIsRefusedWithFileAndLogUnchanged) {
    // Another program's WAL database while it runs (or after it crashed): its main file alone
    // looks empty; the log holds its tables.
    const fs::path live = path("app.db");
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(live.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "PRAGMA journal_mode=WAL; CREATE TABLE accounts (x); INSERT INTO accounts VALUES (7);",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    const fs::path file = path("copy.db");
    for (const char* suffix : {"", "-wal", "-shm"}) fs::copy_file(live.string() + suffix, file.string() + suffix);
    sqlite3_close(db);
    const std::string log_before = sha256_hex(file.string() + "-wal");
    expect_refused_unchanged(file, "another program's database");
    EXPECT_EQ(sha256_hex(file.string() + "-wal"), log_before);
}

TEST_F(DatabaseFileTest, ADirectoryAndADanglingSymlinkAreRefused) {
    fs::create_directory(path("a-dir.db"));
    expect_refused_unchanged(path("a-dir.db"), "not a regular file");
    // Creating through a dangling link would write wherever it points.
    fs::create_symlink(path("elsewhere.db"), path("link.db"));
    expect_refused_unchanged(path("link.db"), "symbolic link to nothing");
    EXPECT_FALSE(fs::exists(path("elsewhere.db")));
}

TEST_F(DatabaseFileTest, AFailedCreationLeavesNoFile) {
    // A full disk, as the file-size limit makes it (for root too): SQLite's first page write
    // fails with EFBIG, and neither the database nor its temporary file may be left behind.
    rlimit old{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit small = old;
    small.rlim_cur = 1024;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    std::string what;
    try {
        Store store(path("gw.db"));
    } catch (const StoreError& e) {
        what = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, old_handler);
    EXPECT_NE(what.find(path("gw.db").string()), std::string::npos) << "no StoreError naming the file: " << what;
    EXPECT_TRUE(fs::is_empty(dir.path())) << "left behind: " << *listing(dir.path()).begin();
}

}  // namespace
}  // namespace reckon::gateway
