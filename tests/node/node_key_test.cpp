// Loading the node key: refused when missing, readable by others, for another node or broken,
// with messages that name the file and flag and never show the key.
#include "node/node_key.hpp"

#include "common/config/config_error.hpp"
#include "tests/node/node_test_util.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace reckon::node {
namespace {

namespace fs = std::filesystem;

std::string error_of(const fs::path& file, std::optional<std::uint16_t> id = std::nullopt) {
    try {
        load_node_key(file, id);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

const std::string kKeyHex = wire::key_to_hex(testing::test_key(1));

TEST(NodeKey, LoadsAnOwnerOnlyFileAndTakesItsNodeId) {
    const testing::TempDir dir("reckon-key");
    const auto file = testing::write_key_file(dir / "k.json", 12);
    const auto k = load_node_key(file, std::nullopt);
    EXPECT_EQ(k.node_id, 12);
    EXPECT_EQ(k.key, testing::test_key(1));
    EXPECT_EQ(load_node_key(file, 12).node_id, 12) << "an explicit id that matches is fine";
    fs::permissions(file, fs::perms::owner_read, fs::perm_options::replace);
    EXPECT_EQ(load_node_key(file, std::nullopt).node_id, 12) << "0400 is fine too";
}

TEST(NodeKey, RefusesAFileOthersCanRead) {
    const testing::TempDir dir("reckon-key");
    const auto file = testing::write_key_file(dir / "k.json", 12, fs::perms::owner_read | fs::perms::owner_write |
                                                                      fs::perms::group_read | fs::perms::others_read);
    const std::string e = error_of(file);
    EXPECT_NE(e.find(file.string()), std::string::npos) << e;
    EXPECT_NE(e.find("--key"), std::string::npos) << e;
    EXPECT_NE(e.find("0644"), std::string::npos) << e;
    EXPECT_EQ(e.find(kKeyHex), std::string::npos) << "never the key: " << e;
    fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_write, fs::perm_options::replace);
    EXPECT_NE(error_of(file).find("0620"), std::string::npos) << error_of(file);
}

TEST(NodeKey, RefusesAMissingFileAndSaysHowToMakeOne) {
    const testing::TempDir dir("reckon-key");
    const std::string missing = error_of(dir / "nope.json");
    EXPECT_NE(missing.find((dir / "nope.json").string()), std::string::npos) << missing;
    EXPECT_NE(missing.find("cannot be read"), std::string::npos) << missing;
    const std::string none = error_of(fs::path());
    EXPECT_NE(none.find("--key"), std::string::npos) << none;
    EXPECT_NE(none.find("reckon-gateway keygen --node-id N --output FILE"), std::string::npos) << none;
}

TEST(NodeKey, RefusesAnotherNodesKey) {
    const testing::TempDir dir("reckon-key");
    const auto file = testing::write_key_file(dir / "k.json", 12);
    const std::string e = error_of(file, 3);
    EXPECT_NE(e.find("--node-id 3"), std::string::npos) << e;
    EXPECT_NE(e.find("node 12"), std::string::npos) << e;
    EXPECT_EQ(e.find(kKeyHex), std::string::npos) << e;
}

TEST(NodeKey, RefusesHostileFilesAsConfigErrors) {
    const testing::TempDir dir("reckon-key");
    const auto file = dir / "k.json";
    const auto write = [&](const std::string& text) {
        std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
        fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
    };
    // Before: nlohmann's out_of_range, not the ConfigError the node reports and exits 2 on.
    write(R"({"format":"reckon-node-key","node_id":1e400,"key":")" + kKeyHex + "\"}");
    EXPECT_NE(error_of(file).find("not JSON"), std::string::npos);
    write(R"({"format":"reckon-node-key","node_id":5,"node_id":6,"key":")" + kKeyHex + "\"}");
    EXPECT_NE(error_of(file).find("appears twice"), std::string::npos);
    // Before: read whole, whatever its size.
    write(std::string(100000, ' '));
    EXPECT_NE(error_of(file).find("larger than 4096 bytes"), std::string::npos);
}

TEST(NodeKey, RefusesABrokenFileWithoutQuotingIt) {
    const testing::TempDir dir("reckon-key");
    const auto file = dir / "k.json";
    std::ofstream(file) << "{\"format\":\"reckon-node-key\",\"node_id\":5,\"key\":\"" << kKeyHex << "\"";  // cut short
    fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
    const std::string e = error_of(file);
    EXPECT_NE(e.find("not JSON"), std::string::npos) << e;
    EXPECT_EQ(e.find(kKeyHex), std::string::npos) << e;
    EXPECT_NE(error_of(dir.path()).find("not a regular file"), std::string::npos);
}

}  // namespace
}  // namespace reckon::node
