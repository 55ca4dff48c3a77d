// Start-up of the real binaries (issues 12 and 13): exit statuses of bad command lines, what
// `serve --db` does with a file that is not its own or when it cannot start, and hostile config
// and key files. Each case runs a binary to completion; none is left running.
#include "tests/integration/process.hpp"
#include "tests/support/polling.hpp"
#include "tests/support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;
using reckon::testing::read_file;
using reckon::testing::RunResult;

const std::string kGatewayBin = RECKON_GATEWAY_BIN;
const std::string kNodeBin = RECKON_NODE_BIN;
const std::string kWebDir = RECKON_WEB_DIR;

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

class StartUpTest : public ::testing::Test {
protected:
    RunResult run(std::vector<std::string> argv) {
        return reckon::testing::run_to_completion(std::move(argv), logs_.path() / ("run-" + std::to_string(++runs_)));
    }
    fs::path path(const std::string& name) const { return dir_.path() / name; }
    std::vector<std::string> serve_args(const fs::path& db) const {
        return {kGatewayBin, "serve", "--db", db.string(), "--web", kWebDir, "--http", "127.0.0.1:0", "--air", "127.0.0.1:0"};
    }

    reckon::testing::TempDir dir_;   // what the binaries are given
    reckon::testing::TempDir logs_;  // their captured output, apart so that dir_'s listing is theirs
    int runs_ = 0;
};

::testing::AssertionResult exited_with(const RunResult& r, int code) {
    if (r.status.exited && r.status.code == code) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "expected exit " << code << ", got " << r.status.describe()
                                         << "\nstdout: " << r.out << "\nstderr: " << r.err.substr(0, 2000);
}

TEST_F(StartUpTest, GatewayWithoutASubcommandIsAUsageErrorShowingTheUsage) {
    const auto r = run({kGatewayBin});
    EXPECT_TRUE(exited_with(r, 2));  // CLI11's RequiredError would say 106
    EXPECT_TRUE(contains(r.err, "A subcommand is required")) << r.err;
    EXPECT_TRUE(contains(r.err, "serve") && contains(r.err, "keygen")) << "the usage lists the subcommands:\n" << r.err;
}

TEST_F(StartUpTest, NodeWithoutASubcommandIsAUsageErrorShowingTheUsage) {
    const auto r = run({kNodeBin});
    EXPECT_TRUE(exited_with(r, 2));
    EXPECT_TRUE(contains(r.err, "run") && contains(r.err, "probe")) << r.err;
}

TEST_F(StartUpTest, AnUnknownFlagIsAUsageErrorOnBothBinaries) {
    EXPECT_TRUE(exited_with(run({kGatewayBin, "serve", "--bogus"}), 2));  // CLI11: 109
    EXPECT_TRUE(exited_with(run({kNodeBin, "run", "--bogus"}), 2));
    EXPECT_TRUE(exited_with(run({kGatewayBin, "--help"}), 0));
}

TEST_F(StartUpTest, ServeOnAPortInUseExitsNamingItAndLeavesNoDatabase) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(::listen(fd, 1), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    const std::string taken = "127.0.0.1:" + std::to_string(ntohs(a.sin_port));

    const auto r = run({kGatewayBin, "serve", "--db", path("gw.db").string(), "--web", kWebDir, "--http", taken, "--air",
                        "127.0.0.1:0"});
    ::close(fd);
    EXPECT_TRUE(exited_with(r, 1));
    EXPECT_TRUE(contains(r.err, "--http " + taken)) << r.err;
    EXPECT_TRUE(fs::is_empty(dir_.path())) << "a database file was left behind";
}

TEST_F(StartUpTest, ServeRefusesAForeignSqliteFileLeavingItAndItsDirectoryUnchanged) {
    const fs::path db = path("other.db");
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(raw, "CREATE TABLE contacts (name TEXT); INSERT INTO contacts VALUES ('ada');", nullptr,
                           nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(raw);
    const std::string before = read_file(db);
    const auto r = run(serve_args(db));
    EXPECT_TRUE(exited_with(r, 1));
    EXPECT_TRUE(contains(r.err, db.string())) << r.err;
    EXPECT_TRUE(read_file(db) == before) << "the file's bytes changed";
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_.path())) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"other.db"}) << "no -wal, -shm or -journal may appear";
}

TEST_F(StartUpTest, HostileConfigFilesEndBothBinariesWithAUsageErrorNamingTheFile) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"overflow.json", R"({"frequency_hz": 1e400})"},
        {"deep.json", std::string(100000, '[') + std::string(100000, ']')},
        {"twice.json", R"({"http": "127.0.0.1:0", "http": "0.0.0.0:80"})"},
        {"not-utf8.json", "{\"spi\": \"\xc3\x28\"}"},
        {"wrong-type.json", R"({"radio_reset": "22"})"},
    };
    for (const auto& [name, text] : cases) {
        const fs::path cfg = path(name);
        std::ofstream(cfg, std::ios::binary) << text;
        auto gateway = serve_args(path("gw.db"));
        gateway.insert(gateway.begin() + 2, {"--config", cfg.string()});
        const auto g = run(gateway);
        EXPECT_TRUE(exited_with(g, 2)) << name;
        EXPECT_TRUE(contains(g.err, cfg.string())) << name << ": " << g.err;
        const auto n = run({kNodeBin, "run", "--config", cfg.string()});
        EXPECT_TRUE(exited_with(n, 2)) << name;
        EXPECT_TRUE(contains(n.err, cfg.string())) << name << ": " << n.err;
        fs::remove(cfg);
    }
    EXPECT_FALSE(fs::exists(path("gw.db")));
}

TEST_F(StartUpTest, AnEndlessConfigDeviceIsRefusedWithoutReadingItAll) {
    // /dev/zero passes CLI11's ExistingFile check; reading it whole would never end.
    const auto g = run({kGatewayBin, "serve", "--config", "/dev/zero", "--db", path("gw.db").string()});
    EXPECT_TRUE(exited_with(g, 2));
    EXPECT_TRUE(contains(g.err, "larger than")) << g.err;
    const auto n = run({kNodeBin, "run", "--config", "/dev/zero"});
    EXPECT_TRUE(exited_with(n, 2));
    EXPECT_TRUE(contains(n.err, "larger than")) << n.err;
}

TEST_F(StartUpTest, AHostileNodeKeyFileIsRefusedNamingIt) {
    for (const std::string& text : {std::string(R"({"format":"reckon-node-key","node_id":1e400,"key":"00"})"),
                                   std::string(R"({"format":"reckon-node-key","node_id":2,"node_id":3,"key":"000102030405060708090a0b0c0d0e0f"})"),
                                   std::string(1 << 20, ' ')}) {
        const fs::path key = path("node.json");
        std::ofstream(key, std::ios::binary) << text;
        fs::permissions(key, fs::perms(0600));
        const auto n = run({kNodeBin, "run", "--key", key.string(), "--air", "127.0.0.1:1", "--http", "127.0.0.1:0"});
        EXPECT_TRUE(n.status.exited && n.status.code != 0) << n.status.describe() << ": " << n.err;
        EXPECT_TRUE(contains(n.err, key.string())) << n.err;
        fs::remove(key);
    }
}

}  // namespace
