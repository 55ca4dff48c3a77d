#include "gateway/store/database_file.hpp"

#include "gateway/store/store.hpp"

#include <sqlite3.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace reckon::gateway {
namespace {

namespace fs = std::filesystem;
using Kind = DatabaseFileKind::Kind;

constexpr std::size_t kHeaderBytes = 100;
constexpr std::string_view kSqliteMagic{"SQLite format 3\0", 16};

DatabaseFileKind refused(std::string reason) {
    DatabaseFileKind k;
    k.kind = Kind::refused;
    k.reason = std::move(reason);
    return k;
}

/// A `file:` URI for sqlite3_open_v2 (SQLITE_OPEN_URI): the absolute path with everything but
/// unreserved characters and '/' percent-encoded (a '?' or '#' in a file name must not start the
/// query), then `query`. "file://" + an absolute path leaves the authority empty, so a path that
/// itself starts with "//" is not read as a host.
std::string file_uri(const fs::path& path, std::string_view query) {
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec);
    const std::string text = (ec ? path : absolute).string();
    std::string uri = "file://";
    for (const char ch : text) {
        const auto c = static_cast<unsigned char>(ch);
        const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '/' ||
                           c == '-' || c == '.' || c == '_' || c == '~';
        if (plain) {
            uri += ch;
        } else {
            char esc[4];
            std::snprintf(esc, sizeof esc, "%%%02X", c);
            uri += esc;
        }
    }
    uri += '?';
    uri += query;
    return uri;
}

/// Runs a query returning one integer; std::nullopt (with `error` set) when it fails.
std::optional<std::int64_t> query_int(sqlite3* db, const char* sql, std::string& error) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) != SQLITE_OK) {
        error = sqlite3_errmsg(db);
        return std::nullopt;
    }
    std::optional<std::int64_t> value;
    const int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        value = sqlite3_column_int64(st, 0);
    } else if (rc == SQLITE_DONE) {
        value = 0;
    } else {
        error = sqlite3_errmsg(db);
    }
    sqlite3_finalize(st);
    return value;
}

/// The names of the ordinary tables (not SQLite's own), in name order; std::nullopt on failure.
std::optional<std::vector<std::string>> table_names(sqlite3* db, std::string& error) {
    sqlite3_stmt* st = nullptr;
    constexpr const char* kSql =
        "SELECT name FROM sqlite_schema WHERE type = 'table' AND name NOT LIKE 'sqlite\\_%' ESCAPE '\\' ORDER BY name";
    if (sqlite3_prepare_v2(db, kSql, -1, &st, nullptr) != SQLITE_OK) {
        error = sqlite3_errmsg(db);
        return std::nullopt;
    }
    std::vector<std::string> names;
    int rc = SQLITE_ROW;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        const auto* text = sqlite3_column_text(st, 0);
        names.emplace_back(text != nullptr ? reinterpret_cast<const char*>(text) : "");
    }
    if (rc != SQLITE_DONE) {
        error = sqlite3_errmsg(db);
        sqlite3_finalize(st);
        return std::nullopt;
    }
    sqlite3_finalize(st);
    return names;
}

/// "'a', 'b', 'c' and 4 more": a foreign file's tables, named for the operator, briefly; names
/// are cut short and bytes outside printable ASCII escaped, since they are another program's.
std::string some_names(const std::vector<std::string>& names) {
    std::string out;
    constexpr std::size_t kShown = 3, kNameChars = 40;
    for (std::size_t i = 0; i < names.size() && i < kShown; ++i) {
        if (i > 0) out += ", ";
        out += '\'';
        std::size_t n = 0;
        for (const char ch : names[i]) {
            if (++n > kNameChars) {
                out += "...";
                break;
            }
            const auto c = static_cast<unsigned char>(ch);
            if (c >= 0x20 && c < 0x7F && c != '\'') {
                out += ch;
            } else {
                char esc[5];
                std::snprintf(esc, sizeof esc, "\\x%02X", c);
                out += esc;
            }
        }
        out += '\'';
    }
    if (names.size() > kShown) out += " and " + std::to_string(names.size() - kShown) + " more";
    return out;
}

bool exists_no_follow(const fs::path& p) {
    struct stat st {};
    return ::lstat(p.c_str(), &st) == 0;
}

}  // namespace

DatabaseFileKind classify_schema(sqlite3* db) {
    std::string error;
    const auto version = query_int(db, "PRAGMA user_version", error);
    if (!version) return refused("cannot be read as an SQLite database: " + error);
    const auto application = query_int(db, "PRAGMA application_id", error);
    if (!application) return refused("cannot be read as an SQLite database: " + error);
    const auto objects = query_int(db, "SELECT count(*) FROM sqlite_schema", error);
    if (!objects) return refused("cannot be read as an SQLite database: " + error);
    const auto tables = table_names(db, error);
    if (!tables) return refused("cannot be read as an SQLite database: " + error);

    DatabaseFileKind k;
    k.schema_version = *version;
    k.application_id = static_cast<std::int32_t>(*application);
    if (k.application_id != 0 && k.application_id != kReckonApplicationId) {
        char id[16];
        std::snprintf(id, sizeof id, "0x%08X", static_cast<std::uint32_t>(k.application_id));
        return refused(std::string("is another application's SQLite database (application_id ") + id +
                       ", Reckon's is 0x52636B6E)");
    }
    if (*version > Store::kSchemaVersion) {
        return refused("has schema version " + std::to_string(*version) +
                       ", newer than this build knows (up to " + std::to_string(Store::kSchemaVersion) +
                       "): a newer Reckon's database, or not a Reckon database");
    }
    if (*version < 0) return refused("has user_version " + std::to_string(*version) + ", which no Reckon writes");
    if (*version == 0) {
        if (*objects == 0) {
            k.kind = Kind::reckon;  // an empty database: nothing in it to lose or to misread
            return k;
        }
        return refused("is an SQLite database without Reckon's schema (user_version 0, tables " +
                       (tables->empty() ? std::string("none, other objects only") : some_names(*tables)) +
                       "): another program's database");
    }
    for (const char* required : {"fixes", "nodes", "tracks"}) {
        bool found = false;
        for (const auto& t : *tables) found = found || t == required;
        if (!found) {
            return refused("has user_version " + std::to_string(*version) + " but no table '" + required +
                           "' (tables " + (tables->empty() ? std::string("none") : some_names(*tables)) +
                           "): another program's database, not Reckon's");
        }
    }
    k.kind = Kind::reckon;
    return k;
}

DatabaseFileKind inspect_database_file(const fs::path& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        if (errno == ENOENT) {
            // A dangling symlink is not "nothing there": creating through it would write
            // wherever it points.
            if (exists_no_follow(path)) return refused("is a symbolic link to nothing");
            DatabaseFileKind k;
            k.kind = Kind::missing;
            return k;
        }
        return refused(std::string("cannot be inspected: ") + std::strerror(errno));
    }
    if (!S_ISREG(st.st_mode)) return refused("is not a regular file");

    // The header, read on a descriptor of our own: the 16-byte magic, then the fields SQLite
    // keeps at fixed offsets (read/write version 18/19: 2 means WAL).
    std::array<unsigned char, kHeaderBytes> header{};
    std::size_t got = 0;
    {
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
        if (fd < 0) return refused(std::string("cannot be read: ") + std::strerror(errno));
        struct stat fst {};
        if (::fstat(fd, &fst) != 0 || !S_ISREG(fst.st_mode)) {
            ::close(fd);
            return refused("is not a regular file");
        }
        while (got < header.size()) {
            const ssize_t n = ::read(fd, header.data() + got, header.size() - got);
            if (n < 0 && errno == EINTR) continue;
            if (n < 0) {
                const int err = errno;
                ::close(fd);
                return refused(std::string("cannot be read: ") + std::strerror(err));
            }
            if (n == 0) break;
            got += static_cast<std::size_t>(n);
        }
        ::close(fd);
    }
    if (got == 0) {
        DatabaseFileKind k;
        k.kind = Kind::empty;
        return k;
    }
    if (got < kHeaderBytes ||
        std::string_view(reinterpret_cast<const char*>(header.data()), kSqliteMagic.size()) != kSqliteMagic) {
        return refused("is not a database: it does not start with SQLite's header \"SQLite format 3\"");
    }
    // The version and application id also sit in the header (offsets 60 and 68), but under WAL
    // the header in the main file may be older than the log's: SQLite reads them below.

    // immutable=1 reads the main file only, with no locks and no side file. That is the whole
    // database unless a write-ahead log lies beside it (its writer crashed or is running): then
    // the newest pages are in the log, and a plain read-only connection reads them through the
    // existing -wal and -shm. It is taken only when both exist, since a read-only connection
    // creates a missing -shm.
    const bool wal_mode = header[18] == 2 || header[19] == 2;
    const std::string text = path.string();
    const bool live_log = wal_mode && exists_no_follow(text + "-wal") && exists_no_follow(text + "-shm");
    sqlite3* db = nullptr;
    const std::string uri = file_uri(path, live_log ? "mode=ro" : "immutable=1");
    const int rc = sqlite3_open_v2(uri.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    if (rc != SQLITE_OK) {
        std::string why = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
        sqlite3_close(db);
        return refused("cannot be opened read-only: " + why);
    }
    // A read-only connection cannot checkpoint anyway; this makes sure closing it never does.
    sqlite3_db_config(db, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 1, nullptr);
    sqlite3_busy_timeout(db, 5000);
    DatabaseFileKind k = classify_schema(db);
    sqlite3_close(db);
    return k;
}

}  // namespace reckon::gateway
