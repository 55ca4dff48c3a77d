#pragma once
// What a `serve --db FILE` path holds, found before anything is written to it: the gateway
// creates a new database where there is none, migrates its own, and refuses everything else
// (another program's SQLite file, a file that is not SQLite, a newer Reckon's database) leaving
// it byte for byte as it was, side files included (docs/security-store.md).

#include <cstdint>
#include <filesystem>
#include <string>

struct sqlite3;

namespace reckon::gateway {

/// PRAGMA application_id of every database this gateway creates or migrates ("Rckn"), so that a
/// later build recognises its own files without guessing from table names. Databases of schema
/// version 1 and 2 written before it existed carry 0 and are recognised by their tables.
inline constexpr std::int32_t kReckonApplicationId = 0x52636B6E;

/// The verdict on a database file.
struct DatabaseFileKind {
    enum class Kind {
        missing,  ///< nothing at the path: a new database is created there
        empty,    ///< a regular file of 0 bytes: SQLite reads it as an empty database, so is it
        reckon,   ///< a Reckon database at `schema_version` (0 only for an empty one): migrated
        refused,  ///< anything else: never opened for writing; `reason` says what it is
    };
    Kind kind = Kind::refused;
    std::int64_t schema_version = 0;
    std::int32_t application_id = 0;
    /// For `refused`: what the file is and why it is not taken ("not a database: ...", "has
    /// schema version 9, newer than ...", "another application's SQLite database ..."), without
    /// the path.
    std::string reason;
};

/// Looks at `path` without changing anything: stat, the first 100 bytes (SQLite's header), and
/// for an SQLite file a read-only connection (`immutable=1` when no write-ahead log is beside it,
/// so no -wal/-shm/-journal file is created; plain read-only through the existing -wal and -shm
/// of a database whose writer crashed or still runs) that reads the schema as
/// classify_schema() does. Never throws: an unreadable path is `refused` with the OS's reason.
DatabaseFileKind inspect_database_file(const std::filesystem::path& path);

/// Classifies the database open on `db` from its user_version, application_id and tables: a
/// Reckon database is one whose application_id is ours or 0 and that either has no schema at all
/// (version 0) or has version 1..Store::kSchemaVersion and the tables nodes, tracks and fixes.
/// Reads only; the Store calls it again under its write lock before migrating, so that what it
/// migrates is what was inspected. Throws nothing; a failed query is `refused` with SQLite's
/// message.
DatabaseFileKind classify_schema(sqlite3* db);

}  // namespace reckon::gateway
