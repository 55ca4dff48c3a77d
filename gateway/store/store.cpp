#include "gateway/store/store.hpp"

#include "gateway/store/database_file.hpp"
#include "gateway/store/sqlite_statement.hpp"

#include <sqlite3.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace reckon::gateway {

namespace {

using detail::Query;
using detail::sqlite_error;
using detail::Statement;
using detail::Transaction;

/// kMigrations[v] takes the schema from user_version v to v + 1. Append new steps; never edit a
/// released one (databases in the field have already run it).
constexpr std::array<std::string_view, Store::kSchemaVersion> kMigrations = {
    // 0 -> 1. Plain CREATE TABLE (no IF NOT EXISTS): a foreign database that happens to have
    // user_version 0 and a table of the same name makes the migration fail loudly instead of
    // being silently adopted.
    //
    // The REAL columns are nullable on purpose: SQLite stores NaN as NULL, and a diverged
    // filter on a node can report NaN; NULL reads back as NaN. fixes is WITHOUT ROWID so the
    // (track_id, seq) primary key is the table itself: lookups by track in seq order and the
    // duplicate check need no second index, and the key also serves the foreign key.
    R"sql(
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
)sql",
    // 1 -> 2 (wire v1). The per-node counters of the authenticated protocol, on the node row:
    // the last accepted uplink counter (NULL: no v1 frame yet, the verifier's first contact),
    // the counter of the next downlink and the last command seq issued. ADD COLUMN keeps every
    // row; nodes heard before v1 get NULL / 0 / 0.
    R"sql(
ALTER TABLE nodes ADD COLUMN last_uplink_counter INTEGER;
ALTER TABLE nodes ADD COLUMN next_downlink_counter INTEGER NOT NULL DEFAULT 0;
ALTER TABLE nodes ADD COLUMN last_command_seq INTEGER NOT NULL DEFAULT 0;
)sql",
};

// The column lists below are read by position in read_node/read_track/read_fix; keep them in
// step.
constexpr std::string_view kNodeColumns =
    "SELECT n.id, n.first_seen_ms, n.last_seen_ms, n.recording,"
    " coalesce((SELECT max(t.id) FROM tracks t WHERE t.node_id = n.id), 0),"
    " (SELECT count(*) FROM tracks t JOIN fixes f ON f.track_id = t.id"
    "  WHERE t.node_id = n.id)"
    " FROM nodes n";
constexpr std::string_view kTrackColumns =
    "SELECT t.id, t.node_id, t.node_track, t.started_ms, t.last_ms, t.recording,"
    " (SELECT count(*) FROM fixes f WHERE f.track_id = t.id)"
    " FROM tracks t";
constexpr std::string_view kFixColumns =
    "SELECT f.track_id, f.received_ms, t.node_id, t.node_track, f.seq, f.t_s,"
    " f.x, f.y, f.z, f.vx, f.vy, f.vz, f.qw, f.qx, f.qy, f.qz, f.stationary, f.recording"
    " FROM fixes f JOIN tracks t ON t.id = f.track_id";

NodeRow read_node(const Query& q) {
    NodeRow row;
    row.id = q.int64(0);
    row.first_seen_ms = q.int64(1);
    row.last_seen_ms = q.int64(2);
    row.recording = q.boolean(3);
    row.current_track_id = q.int64(4);
    row.fix_count = q.int64(5);
    return row;
}

TrackRow read_track(const Query& q) {
    TrackRow row;
    row.id = q.int64(0);
    row.node_id = q.int64(1);
    row.node_track = q.int64(2);
    row.started_ms = q.int64(3);
    row.last_ms = q.int64(4);
    row.recording = q.boolean(5);
    row.fix_count = q.int64(6);
    return row;
}

StoredFix read_fix(const Query& q) {
    StoredFix s;
    s.track_id = q.int64(0);
    s.received_ms = q.int64(1);
    // The narrowing casts undo the widening done on the way in: the stored values came from
    // these very fields.
    s.fix.node_id = static_cast<std::uint16_t>(q.int64(2));
    s.fix.track_id = static_cast<std::uint16_t>(q.int64(3));
    s.fix.seq = static_cast<std::uint32_t>(q.int64(4));
    s.fix.t_s = q.real(5);
    s.fix.pos_m = Eigen::Vector3d(q.real(6), q.real(7), q.real(8));
    s.fix.vel_mps = Eigen::Vector3d(q.real(9), q.real(10), q.real(11));
    // Eigen's constructor takes (w, x, y, z), the order of the columns; its coeffs() storage
    // order is (x, y, z, w), so never go through a raw array here.
    s.fix.q_body_to_enu = Eigen::Quaterniond(q.real(12), q.real(13), q.real(14), q.real(15));
    s.fix.stationary = q.boolean(16);
    s.fix.recording = q.boolean(17);
    return s;
}

/// Runs SQL without results or parameters (PRAGMAs, the migration scripts).
void exec(sqlite3* db, const std::filesystem::path& path, const std::string& sql) {
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) {
        throw sqlite_error(db, path, "cannot execute \"" + sql + "\"");
    }
}

StoreError refused_error(const std::filesystem::path& path, const std::string& reason) {
    return StoreError("database file '" + path.string() + "' " + reason +
                      "; refusing to use it (it is left as it was)");
}

void remove_with_side_files(const std::string& file) noexcept {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) ::unlink((file + suffix).c_str());
}

/// Moves `from` to `to` unless `to` exists (then false, errno EEXIST). Atomic where the file
/// system can (renameat2 RENAME_NOREPLACE, else a hard link), else a check and a rename.
bool rename_no_replace(const std::string& from, const std::string& to) {
    if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return true;
    if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP && errno != EOPNOTSUPP) return false;
    if (::link(from.c_str(), to.c_str()) == 0) {
        ::unlink(from.c_str());
        return true;
    }
    if (errno == EEXIST) return false;
    struct stat st {};
    if (::lstat(to.c_str(), &st) == 0) {
        errno = EEXIST;
        return false;
    }
    return ::rename(from.c_str(), to.c_str()) == 0;
}

/// Creates a new, fully migrated database at `path` (which does not exist): built under a
/// temporary name beside it and moved into place only when complete, so that a crash or a
/// failure (a full disk) never leaves a half-made database under the name, nor any file.
void create_database(const std::filesystem::path& path) {
    std::random_device rd;
    char suffix[32];
    std::snprintf(suffix, sizeof suffix, ".new-%ld-%08x", static_cast<long>(::getpid()), rd());
    const std::string temp = path.string() + suffix;
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOCTTY, 0644);
    if (fd < 0) {
        throw StoreError("SQLite database '" + path.string() + "': cannot create: " + std::strerror(errno));
    }
    ::close(fd);
    try {
        Store fresh(temp);  // an empty file: migrated to the current schema, then closed
    } catch (const StoreError& e) {
        remove_with_side_files(temp);
        throw StoreError("SQLite database '" + path.string() + "': cannot create: " + e.what());
    } catch (...) {
        remove_with_side_files(temp);
        throw;
    }
    if (!rename_no_replace(temp, path.string())) {
        const int err = errno;
        remove_with_side_files(temp);
        throw StoreError("SQLite database '" + path.string() + "': cannot create: " +
                         (err == EEXIST ? std::string("another process created it meanwhile; start again")
                                        : std::string(std::strerror(err))));
    }
}

}  // namespace

struct Store::Statements {
    Statements(sqlite3* db, const std::filesystem::path& path)
        : begin(db, path, "BEGIN IMMEDIATE"),
          commit(db, path, "COMMIT"),
          rollback(db, path, "ROLLBACK"),
          upsert_node(db, path,
                      "INSERT INTO nodes (id, first_seen_ms, last_seen_ms, recording)"
                      " VALUES (?1, ?2, ?2, ?3)"
                      " ON CONFLICT (id) DO UPDATE SET last_seen_ms = excluded.last_seen_ms"),
          set_node_recording(db, path, "UPDATE nodes SET recording = ?2 WHERE id = ?1"),
          track_of_node_track(db, path,
                              "SELECT t.id, (SELECT max(f.seq) FROM fixes f WHERE f.track_id = t.id)"
                              " FROM tracks t WHERE t.node_id = ?1 AND t.node_track = ?2"
                              " ORDER BY t.id DESC LIMIT 1"),
          newest_track_id(db, path, "SELECT max(id) FROM tracks WHERE node_id = ?1"),
          fix_exists(db, path, "SELECT 1 FROM fixes WHERE track_id = ?1 AND seq = ?2"),
          insert_track(db, path,
                       "INSERT INTO tracks (node_id, node_track, started_ms, last_ms, recording)"
                       " VALUES (?1, ?2, ?3, ?3, ?4)"),
          // ?4: the fix is the track's newest, so its recording flag is the track's state (a
          // back-filled older fix must not rewrite it).
          update_track(db, path,
                       "UPDATE tracks SET last_ms = ?2, recording = CASE WHEN ?4 THEN ?3 ELSE recording END"
                       " WHERE id = ?1"),
          set_uplink_counter(db, path, "UPDATE nodes SET last_uplink_counter = ?2 WHERE id = ?1"),
          get_uplink_counter(db, path, "SELECT last_uplink_counter FROM nodes WHERE id = ?1"),
          get_downlink_counter(db, path, "SELECT next_downlink_counter FROM nodes WHERE id = ?1"),
          set_downlink_counter(db, path, "UPDATE nodes SET next_downlink_counter = ?2 WHERE id = ?1"),
          get_command_seq(db, path, "SELECT last_command_seq FROM nodes WHERE id = ?1"),
          set_command_seq(db, path, "UPDATE nodes SET last_command_seq = ?2 WHERE id = ?1"),
          raise_command_seq(db, path,
                            "UPDATE nodes SET last_command_seq = max(last_command_seq, ?2) WHERE id = ?1"),
          insert_fix(db, path,
                     "INSERT INTO fixes (track_id, seq, t_s, x, y, z, vx, vy, vz,"
                     " qw, qx, qy, qz, stationary, recording, received_ms)"
                     " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15,"
                     " ?16)"),
          all_nodes(db, path, std::string(kNodeColumns) + " ORDER BY n.id"),
          one_node(db, path, std::string(kNodeColumns) + " WHERE n.id = ?1"),
          tracks_of_node(db, path,
                         std::string(kTrackColumns) + " WHERE t.node_id = ?1 ORDER BY t.id"),
          one_track(db, path, std::string(kTrackColumns) + " WHERE t.id = ?1"),
          fixes_of_track(db, path,
                         std::string(kFixColumns) +
                             " WHERE f.track_id = ?1 AND f.seq > ?2 ORDER BY f.seq LIMIT ?3"),
          fix_count(db, path, "SELECT count(*) FROM fixes") {}

    Statement begin;
    Statement commit;
    Statement rollback;
    Statement upsert_node;
    Statement set_node_recording;
    Statement track_of_node_track;
    Statement newest_track_id;
    Statement fix_exists;
    Statement insert_track;
    Statement update_track;
    Statement set_uplink_counter;
    Statement get_uplink_counter;
    Statement get_downlink_counter;
    Statement set_downlink_counter;
    Statement get_command_seq;
    Statement set_command_seq;
    Statement raise_command_seq;
    Statement insert_fix;
    Statement all_nodes;
    Statement one_node;
    Statement tracks_of_node;
    Statement one_track;
    Statement fixes_of_track;
    Statement fix_count;
};

Store::Store(const std::filesystem::path& path) : path_(path) {
    // Look before touching: only a missing file, an empty one or a Reckon database is opened for
    // writing; anything else is refused here, by a read-only look that writes nothing.
    const DatabaseFileKind found = inspect_database_file(path_);
    if (found.kind == DatabaseFileKind::Kind::refused) throw refused_error(path_, found.reason);
    if (found.kind == DatabaseFileKind::Kind::missing) create_database(path_);
    // No SQLITE_OPEN_CREATE: the file is there now, and if it vanished since, that is an error,
    // not a reason to make an empty one. No SQLITE_OPEN_URI: the path is a plain file name, and
    // a file named ":memory:" is opened as one, not as SQLite's in-memory database.
    const std::string name = path_ == ":memory:" ? "./:memory:" : path_.string();
    const int rc = sqlite3_open_v2(name.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr);
    if (rc != SQLITE_OK) {
        // open_v2 usually hands out a handle even on failure; it carries the message and must
        // still be closed. Without one (out of memory) fall back to the generic text.
        StoreError error = db_ != nullptr
                               ? sqlite_error(db_, path_, "cannot open")
                               : StoreError("SQLite database '" + path_.string() +
                                            "': cannot open: " + sqlite3_errstr(rc));
        close();
        throw error;
    }
    try {
        open_and_migrate();
    } catch (...) {
        // The destructor does not run for a throwing constructor.
        close();
        throw;
    }
}

void Store::open_and_migrate() {
    // Extended result codes make sqlite3_errmsg no less readable but the codes more precise
    // should anyone log them later; cheap to have.
    sqlite3_extended_result_codes(db_, 1);
    if (sqlite3_busy_timeout(db_, 5000) != SQLITE_OK) {
        throw sqlite_error(db_, path_, "cannot set busy timeout");
    }
    // Until the file is known to be ours, closing this connection must not checkpoint a
    // write-ahead log into it.
    sqlite3_db_config(db_, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 1, nullptr);

    // One transaction for the check and all steps: a crash midway leaves the old version, not
    // half a schema. The schema is classified again under the write lock, before anything is
    // written: another process may have changed the file since inspect_database_file looked.
    // The journal mode is switched only after this, so a refused or failed file keeps its own.
    exec(db_, path_, "BEGIN IMMEDIATE");
    try {
        const DatabaseFileKind locked = classify_schema(db_);
        if (locked.kind != DatabaseFileKind::Kind::reckon) throw refused_error(path_, locked.reason);
        for (std::int64_t v = locked.schema_version; v < kSchemaVersion; ++v) {
            exec(db_, path_, std::string(kMigrations[static_cast<std::size_t>(v)]));
        }
        if (locked.schema_version < kSchemaVersion) {
            exec(db_, path_, "PRAGMA user_version=" + std::to_string(kSchemaVersion));
        }
        // Databases from before the application id get it now: they are recognised ours.
        if (locked.application_id != kReckonApplicationId) {
            exec(db_, path_, "PRAGMA application_id=" + std::to_string(kReckonApplicationId));
        }
        exec(db_, path_, "COMMIT");
    } catch (...) {
        if (sqlite3_get_autocommit(db_) == 0) {
            sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
        }
        throw;
    }
    sqlite3_db_config(db_, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 0, nullptr);

    {
        // journal_mode answers with the mode now in effect; SQLite silently keeps the old one
        // when WAL is impossible (e.g. no shared memory), so check.
        const Statement st(db_, path_, "PRAGMA journal_mode=WAL");
        Query q(st);
        const std::string mode = q.step() ? q.text(0) : std::string();
        if (mode != "wal") {
            throw StoreError("SQLite database '" + path_.string() +
                             "': cannot switch to WAL journal mode (got '" + mode + "')");
        }
    }
    // Both are per-connection settings, and foreign_keys is a no-op inside a transaction, so
    // they go here, outside one.
    exec(db_, path_, "PRAGMA synchronous=NORMAL");
    exec(db_, path_, "PRAGMA foreign_keys=ON");

    // Prepared after the migration: preparing needs the tables to exist.
    stmts_ = std::make_unique<Statements>(db_, path_);
}

Store::~Store() { close(); }

Store::Store(Store&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)),
      path_(std::move(other.path_)),
      stmts_(std::move(other.stmts_)) {}

Store& Store::operator=(Store&& other) noexcept {
    if (this != &other) {
        close();
        db_ = std::exchange(other.db_, nullptr);
        path_ = std::move(other.path_);
        stmts_ = std::move(other.stmts_);
    }
    return *this;
}

void Store::close() noexcept {
    // Statements first: sqlite3_close refuses (SQLITE_BUSY) while any are unfinalized.
    stmts_.reset();
    if (db_ != nullptr) {
        sqlite3_close(db_);
        db_ = nullptr;
    }
}

const Store::Statements& Store::statements() const {
    if (!stmts_) throw StoreError("Store used after it was moved from");
    return *stmts_;
}

// Track assignment, per fix: the fix goes to the node's newest gateway track T with the fix's
// node-local track number.
//   - no such T                          -> new track (a new recording or run of the node)
//   - (T, fix.seq) already stored         -> duplicate: the same fix heard twice (two receive
//                                            paths, a re-sent batch); ignored, only last_seen
//                                            moves
//   - otherwise                           -> stored in T at its seq, wherever that falls: fixes
//                                            re-sent after a link outage fill their gap
// In wire v1 seq is the node's time in 10 ms ticks, which restarts with each run of the node;
// the node then takes a new track number (it persists the last one), so a node restart opens a
// new track by the first rule. (v0 had no such promise and guessed restarts from seq going back;
// that guess would now tear every back-filled fix into a track of its own.)
// Only the track's newest fix sets the track's recording state, and only a newest fix of the
// node's newest track sets the node's, so a late fix never rewrites the present.
std::optional<StoredFix> Store::store_fix(const Fix& fix, std::int64_t received_ms) {
    const Statements& s = statements();
    const auto node_id = static_cast<std::int64_t>(fix.node_id);
    const auto node_track = static_cast<std::int64_t>(fix.track_id);
    const auto seq = static_cast<std::int64_t>(fix.seq);

    std::int64_t track_id = 0;
    bool found = false;
    bool newest_in_track = true;
    {
        // Scoped so both queries are reset (their read cursors closed) before any COMMIT.
        Query q(s.track_of_node_track);
        q.bind(1, node_id).bind(2, node_track);
        if (q.step()) {
            found = true;
            track_id = q.int64(0);
            if (!q.is_null(1)) newest_in_track = seq > q.int64(1);
            Query exists(s.fix_exists);
            exists.bind(1, track_id).bind(2, seq);
            if (exists.step()) return std::nullopt;
        }
    }

    if (!found) {
        Query(s.insert_track)
            .bind(1, node_id)
            .bind(2, node_track)
            .bind(3, received_ms)
            .bind(4, fix.recording)
            .run();
        track_id = sqlite3_last_insert_rowid(db_);
    } else {
        Query(s.update_track)
            .bind(1, track_id)
            .bind(2, received_ms)
            .bind(3, fix.recording)
            .bind(4, newest_in_track)
            .run();
    }

    const Eigen::Quaterniond& q = fix.q_body_to_enu;
    Query(s.insert_fix)
        .bind(1, track_id)
        .bind(2, seq)
        .bind(3, fix.t_s)
        .bind(4, fix.pos_m.x())
        .bind(5, fix.pos_m.y())
        .bind(6, fix.pos_m.z())
        .bind(7, fix.vel_mps.x())
        .bind(8, fix.vel_mps.y())
        .bind(9, fix.vel_mps.z())
        .bind(10, q.w())
        .bind(11, q.x())
        .bind(12, q.y())
        .bind(13, q.z())
        .bind(14, fix.stationary)
        .bind(15, fix.recording)
        .bind(16, received_ms)
        .run();

    bool newest_track = false;
    {
        Query n(s.newest_track_id);
        n.bind(1, node_id);
        newest_track = n.step() && n.int64(0) == track_id;
    }
    if (newest_track && newest_in_track) {
        Query(s.set_node_recording).bind(1, node_id).bind(2, fix.recording).run();
    }
    return StoredFix{track_id, received_ms, fix};
}

std::optional<StoredFix> Store::append(const Fix& fix, std::int64_t received_ms) {
    const Statements& s = statements();
    Transaction tx(s.begin, s.commit, s.rollback);
    // Recording is only set on first sight here; for a known node store_fix updates it once it
    // knows the fix is not a (possibly stale) duplicate.
    Query(s.upsert_node)
        .bind(1, static_cast<std::int64_t>(fix.node_id))
        .bind(2, received_ms)
        .bind(3, fix.recording)
        .run();
    auto stored = store_fix(fix, received_ms);
    tx.commit();  // for a duplicate this keeps the last_seen update, nothing else was written
    return stored;
}

BatchResult Store::accept_batch(std::uint16_t node_id, std::uint32_t counter, std::span<const Fix> fixes,
                                std::int64_t received_ms) {
    const Statements& s = statements();
    for (const Fix& f : fixes) {
        if (f.node_id != node_id) {
            throw std::invalid_argument("Store::accept_batch: a fix of node " + std::to_string(f.node_id) +
                                        " in a frame of node " + std::to_string(node_id));
        }
    }
    Transaction tx(s.begin, s.commit, s.rollback);
    const auto id = static_cast<std::int64_t>(node_id);
    Query(s.upsert_node)
        .bind(1, id)
        .bind(2, received_ms)
        .bind(3, !fixes.empty() && fixes.front().recording)
        .run();
    Query(s.set_uplink_counter).bind(1, id).bind(2, static_cast<std::int64_t>(counter)).run();
    BatchResult result;
    for (const Fix& f : fixes) {
        if (auto stored = store_fix(f, received_ms)) {
            result.stored.push_back(std::move(*stored));
        } else {
            ++result.duplicates;
        }
    }
    tx.commit();
    return result;
}

void Store::accept_frame(std::uint16_t node_id, std::uint32_t counter, std::int64_t received_ms,
                         std::optional<bool> recording) {
    const Statements& s = statements();
    Transaction tx(s.begin, s.commit, s.rollback);
    const auto id = static_cast<std::int64_t>(node_id);
    Query(s.upsert_node).bind(1, id).bind(2, received_ms).bind(3, recording.value_or(false)).run();
    Query(s.set_uplink_counter).bind(1, id).bind(2, static_cast<std::int64_t>(counter)).run();
    if (recording) Query(s.set_node_recording).bind(1, id).bind(2, *recording).run();
    tx.commit();
}

std::optional<std::uint32_t> Store::last_uplink_counter(std::uint16_t node_id) const {
    Query q(statements().get_uplink_counter);
    q.bind(1, static_cast<std::int64_t>(node_id));
    if (!q.step() || q.is_null(0)) return std::nullopt;
    return static_cast<std::uint32_t>(q.int64(0));
}

namespace {

StoreError no_node_error(const std::filesystem::path& path, std::uint16_t node_id) {
    return StoreError("SQLite database '" + path.string() + "': node " + std::to_string(node_id) +
                      " is not in the database");
}

}  // namespace

std::int64_t Store::increment_node_value(std::uint16_t node_id, const detail::Statement& get,
                                         const detail::Statement& set, std::int64_t highest_allowed,
                                         const char* used_up) {
    const Statements& s = statements();
    const auto id = static_cast<std::int64_t>(node_id);
    Transaction tx(s.begin, s.commit, s.rollback);
    std::int64_t value = 0;
    {
        Query q(get);
        q.bind(1, id);
        if (!q.step()) throw no_node_error(path_, node_id);
        value = q.int64(0);
    }
    if (value < 0 || value > highest_allowed) {
        throw StoreError("SQLite database '" + path_.string() + "': node " + std::to_string(node_id) + " " + used_up);
    }
    Query(set).bind(1, id).bind(2, value + 1).run();
    tx.commit();
    return value;
}

std::uint32_t Store::take_downlink_counter(std::uint16_t node_id) {
    // The stored value is the next counter to use.
    return static_cast<std::uint32_t>(increment_node_value(node_id, statements().get_downlink_counter,
                                                           statements().set_downlink_counter, 0xFFFFFFFF,
                                                           "has used up its 2^32 downlink counters; it needs a new key"));
}

std::uint32_t Store::take_command_seq(std::uint16_t node_id) {
    // The stored value is the last seq issued.
    return static_cast<std::uint32_t>(increment_node_value(node_id, statements().get_command_seq,
                                                           statements().set_command_seq, 0xFFFFFFFE,
                                                           "has used up its command numbers") +
                                      1);
}

void Store::note_command_seq(std::uint16_t node_id, std::uint32_t seq) {
    Query(statements().raise_command_seq)
        .bind(1, static_cast<std::int64_t>(node_id))
        .bind(2, static_cast<std::int64_t>(seq))
        .run();
}

std::uint32_t Store::last_command_seq(std::uint16_t node_id) const {
    Query q(statements().get_command_seq);
    q.bind(1, static_cast<std::int64_t>(node_id));
    return q.step() ? static_cast<std::uint32_t>(q.int64(0)) : 0;
}

std::vector<NodeRow> Store::nodes() const {
    Query q(statements().all_nodes);
    std::vector<NodeRow> rows;
    while (q.step()) rows.push_back(read_node(q));
    return rows;
}

std::optional<NodeRow> Store::node(std::int64_t node_id) const {
    Query q(statements().one_node);
    q.bind(1, node_id);
    if (!q.step()) return std::nullopt;
    return read_node(q);
}

std::vector<TrackRow> Store::tracks_of_node(std::int64_t node_id) const {
    Query q(statements().tracks_of_node);
    q.bind(1, node_id);
    std::vector<TrackRow> rows;
    while (q.step()) rows.push_back(read_track(q));
    return rows;
}

std::optional<TrackRow> Store::track(std::int64_t track_id) const {
    Query q(statements().one_track);
    q.bind(1, track_id);
    if (!q.step()) return std::nullopt;
    return read_track(q);
}

std::vector<StoredFix> Store::fixes_of_track(std::int64_t track_id, std::int64_t after_seq,
                                             std::int64_t limit) const {
    const Statements& s = statements();
    // SQLite reads a negative LIMIT as "no limit"; "at most limit" means none for limit <= 0.
    if (limit <= 0) return {};
    Query q(s.fixes_of_track);
    q.bind(1, track_id).bind(2, after_seq).bind(3, limit);
    std::vector<StoredFix> rows;
    while (q.step()) rows.push_back(read_fix(q));
    return rows;
}

std::optional<std::int64_t> Store::newest_fix_seq(std::uint16_t node_id, std::uint16_t node_track) const {
    Query q(statements().track_of_node_track);
    q.bind(1, std::int64_t{node_id}).bind(2, std::int64_t{node_track});
    if (!q.step() || q.is_null(1)) return std::nullopt;
    return q.int64(1);
}

std::int64_t Store::fix_count() const {
    Query q(statements().fix_count);
    return q.step() ? q.int64(0) : 0;
}

}  // namespace reckon::gateway
