#pragma once

#include "common/nav/fix.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;

namespace reckon::gateway {

namespace detail {
class Statement;
}

/// Raised when the database cannot be opened, migrated or written; the message names the file
/// and SQLite's own reason.
class StoreError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct NodeRow {
    std::int64_t id = 0;
    std::int64_t first_seen_ms = 0;  ///< gateway wall clock, ms since the Unix epoch
    std::int64_t last_seen_ms = 0;
    std::int64_t current_track_id = 0;  ///< gateway track id of the newest track (0: none)
    bool recording = false;             ///< as reported by the node's newest fix
    std::int64_t fix_count = 0;
};

struct TrackRow {
    std::int64_t id = 0;  ///< gateway-wide track id
    std::int64_t node_id = 0;
    std::int64_t node_track = 0;  ///< the node's own track number (Fix::track_id)
    std::int64_t started_ms = 0;
    std::int64_t last_ms = 0;
    std::int64_t fix_count = 0;
    bool recording = false;  ///< the track's newest fix had the recording flag
};

struct StoredFix {
    std::int64_t track_id = 0;  ///< gateway track id the fix went to
    std::int64_t received_ms = 0;
    Fix fix;
};

/// What became of the fixes of one accepted position batch.
struct BatchResult {
    std::vector<StoredFix> stored;  ///< the fixes that were new, in the batch's order
    std::size_t duplicates = 0;     ///< fixes already stored (a re-sent or re-heard fix)
};

/// The gateway's SQLite database: nodes, tracks and fixes. One connection per Store; a Store is
/// used from one thread at a time. WAL mode so that readers on other connections never block
/// the writer.
class Store {
public:
    /// Opens and migrates (PRAGMA user_version) the Reckon database at `path`, or creates it
    /// when nothing is there (complete or not at all: built under a temporary name beside it).
    /// Anything else at `path` (inspect_database_file: a file that is not SQLite, another
    /// program's database, a newer Reckon's) throws StoreError naming the file and what it is,
    /// and is left byte for byte as it was, with no side file created.
    explicit Store(const std::filesystem::path& path);
    ~Store();
    Store(const Store&) = delete;
    Store& operator=(const Store&) = delete;
    Store(Store&&) noexcept;
    Store& operator=(Store&&) noexcept;

    /// Stores one fix received at `received_ms`, creating the node on first sight. A fix goes
    /// to the node's newest gateway track with the fix's node-local track number (a new one
    /// when there is none), in seq order wherever it falls, so back-filled fixes land in their
    /// gap. A fix whose (node, node track, seq) is already stored is ignored (returns
    /// std::nullopt): the same fix heard twice is stored once.
    std::optional<StoredFix> append(const Fix& fix, std::int64_t received_ms);

    /// An accepted uplink frame of `node_id` with full counter `counter` carrying `fixes`: in
    /// ONE transaction, records the counter as the node's last accepted uplink counter, moves
    /// last_seen, and stores each fix as append() does. Either all of it is written or, on a
    /// StoreError, none.
    BatchResult accept_batch(std::uint16_t node_id, std::uint32_t counter, std::span<const Fix> fixes,
                             std::int64_t received_ms);
    /// An accepted uplink frame without fixes (status, command ack): records the counter and
    /// last_seen, creating the node on first sight; `recording`, when given (a status), becomes
    /// the node's recording state.
    void accept_frame(std::uint16_t node_id, std::uint32_t counter, std::int64_t received_ms,
                      std::optional<bool> recording = std::nullopt);
    /// The last accepted uplink counter of the node, or std::nullopt before its first v1 frame.
    std::optional<std::uint32_t> last_uplink_counter(std::uint16_t node_id) const;

    /// The downlink counter for the node's next downlink, and persists counter + 1 before
    /// returning, so no counter is ever used twice. Counts from 0; throws StoreError for a node
    /// not in the database or a counter space used up (2^32 downlinks).
    std::uint32_t take_downlink_counter(std::uint16_t node_id);
    /// The next command seq for the node (the last one + 1, from 1), persisted before returning;
    /// throws StoreError for a node not in the database.
    std::uint32_t take_command_seq(std::uint16_t node_id);
    /// Raises the node's last command seq to `seq` if it is lower (the node acked a number this
    /// database never issued, e.g. after a database was replaced), so that no later command
    /// reuses it.
    void note_command_seq(std::uint16_t node_id, std::uint32_t seq);
    std::uint32_t last_command_seq(std::uint16_t node_id) const;

    std::vector<NodeRow> nodes() const;
    std::optional<NodeRow> node(std::int64_t node_id) const;
    std::vector<TrackRow> tracks_of_node(std::int64_t node_id) const;
    std::optional<TrackRow> track(std::int64_t track_id) const;
    /// Fixes of a track in sequence order with seq > after_seq, at most `limit` of them.
    std::vector<StoredFix> fixes_of_track(std::int64_t track_id, std::int64_t after_seq = -1,
                                          std::int64_t limit = 100000) const;
    std::int64_t fix_count() const;
    /// The newest seq (wire v1: node time in 10 ms ticks) stored in the node's newest gateway
    /// track with node-local track number `node_track`; std::nullopt when there is none. The
    /// reference a wrapped key time is placed against.
    std::optional<std::int64_t> newest_fix_seq(std::uint16_t node_id, std::uint16_t node_track) const;

    /// The schema version this build writes (PRAGMA user_version after migration).
    static constexpr int kSchemaVersion = 2;

private:
    struct Statements;  // the prepared statements, defined in store.cpp

    void open_and_migrate();
    /// The body of append(), inside the caller's transaction, after the node row exists.
    std::optional<StoredFix> store_fix(const Fix& fix, std::int64_t received_ms);
    void close() noexcept;
    /// The prepared statements; throws StoreError on a moved-from Store.
    const Statements& statements() const;
    /// In one transaction: reads a per-node value with `get`, refuses it above `highest_allowed`
    /// (StoreError "node N <used_up>"), stores value + 1 with `set`, returns the value read.
    std::int64_t increment_node_value(std::uint16_t node_id, const detail::Statement& get, const detail::Statement& set,
                                      std::int64_t highest_allowed, const char* used_up);

    sqlite3* db_ = nullptr;
    std::filesystem::path path_;
    // Heap-allocated so that its address (and the statements' references into it) survive
    // moving the Store.
    std::unique_ptr<Statements> stmts_;
};

}  // namespace reckon::gateway
