#include "gateway/commands/serve_command.hpp"
#include "gateway/store/store.hpp"

#include "command_runner.hpp"
#include "test_db.hpp"

#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <sqlite3.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace reckon::gateway {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHex = "00112233445566778899aabbccddeeff";

// Only the paths that refuse to start: a serve that starts runs until signalled.
class ServeKeysTest : public ::testing::Test {
protected:
    testing::Outcome serve(const fs::path& keys) {
        return testing::run_command<ServeCommand>(
            "serve", {"--web", RECKON_SOURCE_DIR "/web", "--db", (dir.path() / "gw.db").string(), "--http",
                      "127.0.0.1:0", "--air", "127.0.0.1:0", "--keys", keys.string()});
    }
    testing::TempDir dir;
};

TEST_F(ServeKeysTest, AKeyFileOthersCanReadRefusesStartNamingIt) {
    const fs::path keys = dir.path() / "keys";
    fs::create_directory(keys);
    const fs::path file = keys / "node3.json";
    std::ofstream(file) << "{\"format\":\"reckon-node-key\",\"node_id\":3,\"key\":\"" << kHex << "\"}\n";
    fs::permissions(file, fs::perms(0644));
    const auto o = serve(keys);
    EXPECT_EQ(o.status, 2);
    EXPECT_NE(o.err.find("--keys (keys)"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find(file.string()), std::string::npos) << o.err;
    EXPECT_EQ(o.err.find(kHex), std::string::npos) << o.err;
    EXPECT_EQ(o.out, "");
    EXPECT_FALSE(fs::exists(dir.path() / "gw.db"));  // refused before anything was opened
}

TEST_F(ServeKeysTest, AMissingDirectoryRefusesStart) {
    const auto o = serve(dir.path() / "nope");
    EXPECT_EQ(o.status, 2);
    EXPECT_NE(o.err.find("--keys (keys)"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("not a directory"), std::string::npos) << o.err;
}

TEST_F(ServeKeysTest, AMaxConnectionsOutOfRangeRefusesStart) {
    for (const char* n : {"0", "-1", "1000001"}) {
        const auto o = testing::run_command<ServeCommand>(
            "serve", {"--web", RECKON_SOURCE_DIR "/web", "--db", (dir.path() / "gw.db").string(), "--http", "127.0.0.1:0",
                      "--air", "127.0.0.1:0", "--max-connections", n});
        EXPECT_EQ(o.status, 2) << n;
        EXPECT_NE(o.err.find("--max-connections"), std::string::npos) << o.err;
    }
}

// --- The top level: no subcommand is a usage error, exit 2 with the usage (not CLI11's 106) --

int top_level_status(std::vector<std::string> args, std::string& err_text) {
    CLI::App app{"reckon-gateway"};
    app.require_subcommand(1);
    ServeCommand serve_cmd(app);
    std::reverse(args.begin(), args.end());
    std::stringstream out, err;
    int status = 0;
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        status = parse_error_status(app, e, out, err);
    }
    err_text = err.str();
    return status;
}

TEST(GatewayTopLevel, NoSubcommandIsAUsageErrorShowingTheUsage) {
    std::string err;
    EXPECT_EQ(top_level_status({}, err), 2);
    EXPECT_NE(err.find("A subcommand is required"), std::string::npos) << err;
    EXPECT_NE(err.find("serve"), std::string::npos) << "the usage lists the subcommands:\n" << err;
    EXPECT_EQ(top_level_status({"serve", "--bogus"}, err), 2);  // CLI11 says 109
    EXPECT_NE(err.find("--bogus"), std::string::npos) << err;
    EXPECT_EQ(top_level_status({"--help"}, err), 0);
}

// --- --db and start-up order ------------------------------------------------------------------

/// A loopback socket holding a port, as another program would: TCP listening, or UDP bound.
class TakenPort {
public:
    explicit TakenPort(int type) : fd_(::socket(AF_INET, type, 0)) {
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
        if (type == SOCK_STREAM) {
            EXPECT_EQ(::listen(fd_, 1), 0);
        }
        socklen_t len = sizeof a;
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
        port_ = ntohs(a.sin_port);
    }
    ~TakenPort() { ::close(fd_); }
    TakenPort(const TakenPort&) = delete;
    TakenPort& operator=(const TakenPort&) = delete;
    std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

private:
    int fd_;
    int port_ = 0;
};

std::string sha256_of(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_Digest(bytes.data(), bytes.size(), digest, &n, EVP_sha256(), nullptr);
    return std::string(reinterpret_cast<const char*>(digest), n);
}

std::set<std::string> names_in(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

class ServeStartTest : public ::testing::Test {
protected:
    testing::Outcome serve(std::vector<std::string> args) {
        std::vector<std::string> all = {"--web", RECKON_SOURCE_DIR "/web"};
        all.insert(all.end(), args.begin(), args.end());
        return testing::run_command<ServeCommand>("serve", all);
    }
    fs::path db() const { return dir.path() / "gw.db"; }
    testing::TempDir dir;
};

TEST_F(ServeStartTest, AnHttpPortInUseLeavesNoDatabaseBehind) {
    const TakenPort taken(SOCK_STREAM);
    const auto o = serve({"--db", db().string(), "--http", taken.address(), "--air", "127.0.0.1:0"});
    EXPECT_EQ(o.status, 1) << o.err;
    EXPECT_NE(o.err.find("--http " + taken.address()), std::string::npos) << o.err;
    EXPECT_EQ(o.out, "");
    EXPECT_TRUE(fs::is_empty(dir.path())) << "left behind: " << *names_in(dir.path()).begin();
}

TEST_F(ServeStartTest, AnAirPortInUseLeavesNoDatabaseBehind) {
    const TakenPort taken(SOCK_DGRAM);
    const auto o = serve({"--db", db().string(), "--http", "127.0.0.1:0", "--air", taken.address()});
    EXPECT_EQ(o.status, 1) << o.err;
    EXPECT_NE(o.err.find("--air " + taken.address()), std::string::npos) << o.err;
    EXPECT_TRUE(fs::is_empty(dir.path())) << "left behind: " << *names_in(dir.path()).begin();
}

TEST_F(ServeStartTest, APortInUseKeepsAnExistingDatabase) {
    { Store existing(db()); }
    const auto before = names_in(dir.path());
    const TakenPort taken(SOCK_STREAM);
    const auto o = serve({"--db", db().string(), "--http", taken.address(), "--air", "127.0.0.1:0"});
    EXPECT_EQ(o.status, 1) << o.err;
    EXPECT_EQ(names_in(dir.path()), before);
    EXPECT_NO_THROW(Store{db()});
}

TEST_F(ServeStartTest, AForeignSqliteFileIsRefusedByteForByteUnchanged) {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db().c_str(), &raw), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(raw, "CREATE TABLE recipes (name TEXT); INSERT INTO recipes VALUES ('soup');", nullptr, nullptr,
                           nullptr),
              SQLITE_OK);
    sqlite3_close(raw);
    const std::string before = sha256_of(db());
    const auto names = names_in(dir.path());
    const auto o = serve({"--db", db().string(), "--http", "127.0.0.1:0", "--air", "127.0.0.1:0"});
    EXPECT_EQ(o.status, 1) << o.err;
    EXPECT_NE(o.err.find(db().string()), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("another program's database"), std::string::npos) << o.err;
    EXPECT_EQ(o.out, "");
    EXPECT_EQ(sha256_of(db()), before);
    EXPECT_EQ(names_in(dir.path()), names) << "no -wal, -shm or -journal beside it";
}

TEST_F(ServeStartTest, KeyFilesThatAreNotReadAreNamedWithTheReason) {
    const fs::path keys = dir.path() / "keys";
    fs::create_directory(keys);
    const auto key_file = [&](const std::string& name, int node) {
        const fs::path f = keys / name;
        std::ofstream(f) << "{\"format\":\"reckon-node-key\",\"node_id\":" << node << ",\"key\":\"" << kHex << "\"}\n";
        fs::permissions(f, fs::perms(0600));
    };
    key_file("node-3.json", 3);
    key_file("node-4.json.bak", 4);
    key_file("NODE-5.JSON", 5);
    key_file("node-6", 6);
    fs::create_directory(keys / "old");
    // Start-up then fails on the port, so that the in-process serve returns.
    const TakenPort taken(SOCK_STREAM);
    const auto o = serve({"--db", db().string(), "--http", taken.address(), "--air", "127.0.0.1:0", "--keys",
                          keys.string()});
    EXPECT_EQ(o.status, 1) << o.err;
    EXPECT_NE(o.err.find("trusting 1 node key"), std::string::npos) << o.err;
    for (const char* name : {"node-4.json.bak", "NODE-5.JSON", "node-6", "old"}) {
        EXPECT_NE(o.err.find("ignoring '" + (keys / name).string() + "'"), std::string::npos) << name << "\n" << o.err;
    }
    EXPECT_NE(o.err.find("'.JSON', and only names ending in '.json' (lower case)"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("a directory"), std::string::npos) << o.err;
    EXPECT_EQ(o.err.find("ignoring '" + (keys / "node-3.json").string()), std::string::npos) << o.err;
    EXPECT_EQ(o.err.find(kHex), std::string::npos) << o.err;
}

TEST_F(ServeStartTest, HostileConfigFilesAreUsageErrorsNamingTheFile) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"overflow.json", R"({"ws_queue_limit": 1e400})"},
        {"deep.json", std::string(5000, '[') + std::string(5000, ']')},
        {"twice.json", R"({"db": "a.db", "db": "b.db"})"},
        {"utf8.json", "{\"spi\": \"\xff\xfe\"}"},
        {"nul.json", R"({"db": "gw.db\u0000/etc/passwd"})"},
        {"wide.json", R"({"radio_reset": 4294967318})"},
        {"huge.json", "{\"http\": \"" + std::string(2 << 20, 'a') + "\"}"},
    };
    for (const auto& [name, text] : cases) {
        const fs::path cfg = dir.path() / name;
        std::ofstream(cfg, std::ios::binary) << text;
        const auto o = serve({"--config", cfg.string(), "--db", db().string(), "--http", "127.0.0.1:0", "--air", "127.0.0.1:0"});
        EXPECT_EQ(o.status, 2) << name << ": " << o.err;
        EXPECT_NE(o.err.find(cfg.string()), std::string::npos) << name << ": " << o.err;
        EXPECT_LT(o.err.size(), 1000u) << name;
        fs::remove(cfg);
    }
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST_F(ServeKeysTest, WebSocketBoundsOutOfRangeRefuseStartNamingTheFlag) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--max-ws-clients", "0"}, {"--max-ws-clients", "100001"}, {"--ws-idle-timeout", "1"}};
    for (const auto& [flag, value] : cases) {
        const auto o = testing::run_command<ServeCommand>(
            "serve", {"--web", RECKON_SOURCE_DIR "/web", "--db", (dir.path() / "gw.db").string(), "--http", "127.0.0.1:0",
                      "--air", "127.0.0.1:0", flag, value});
        EXPECT_EQ(o.status, 2) << flag << " " << value;
        EXPECT_NE(o.err.find(flag + " must be"), std::string::npos) << o.err;
        EXPECT_FALSE(fs::exists(dir.path() / "gw.db"));
    }
}

}  // namespace
}  // namespace reckon::gateway
