#include "gateway/commands/serve_command.hpp"

#include "command_runner.hpp"
#include "test_db.hpp"

#include <gtest/gtest.h>

#include <fstream>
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
