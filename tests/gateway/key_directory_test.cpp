#include "gateway/key_directory.hpp"

#include "common/wire/key_file.hpp"
#include "test_db.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

namespace reckon::gateway {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHexA = "000102030405060708090a0b0c0d0e0f";
constexpr const char* kHexB = "f0e0d0c0b0a090807060504030201000";

void write(const fs::path& file, const std::string& text, fs::perms mode = fs::perms::owner_read | fs::perms::owner_write) {
    std::ofstream(file) << text;
    fs::permissions(file, mode);
}

std::string key_json(int node, const char* hex) {
    return std::string("{\"format\":\"reckon-node-key\",\"node_id\":") + std::to_string(node) + ",\"key\":\"" + hex + "\"}\n";
}

std::string error_of(const fs::path& dir) {
    try {
        load_key_directory(dir);
    } catch (const KeyDirectoryError& e) {
        return e.what();
    }
    return "";
}

TEST(KeyDirectory, LoadsEveryJsonKeyFileAndIgnoresOtherNames) {
    testing::TempDir dir;
    write(dir.path() / "node1.json", key_json(1, kHexA));
    write(dir.path() / "node7.json", key_json(7, kHexB), fs::perms::owner_read);  // 0400 is fine too
    write(dir.path() / "README.txt", "not a key", fs::perms::owner_read | fs::perms::others_read);
    const auto table = load_key_directory(dir.path());
    ASSERT_EQ(table.size(), 2u);
    EXPECT_EQ(wire::key_to_hex(table.at(1).key), kHexA);
    EXPECT_EQ(wire::key_to_hex(table.at(7).key), kHexB);
    EXPECT_FALSE(table.at(1).last_counter);
}

TEST(KeyDirectory, EntriesNotReadAreListedWithTheReason) {
    testing::TempDir dir;
    write(dir.path() / "node1.json", key_json(1, kHexA));
    write(dir.path() / "node2.json.bak", key_json(2, kHexB));
    write(dir.path() / "NODE3.JSON", key_json(3, kHexB));
    fs::create_directory(dir.path() / "archive");
    std::vector<IgnoredKeyEntry> ignored;
    const auto table = load_key_directory(dir.path(), &ignored);
    EXPECT_EQ(table.size(), 1u);
    ASSERT_EQ(ignored.size(), 3u);
    // In name order: "NODE3.JSON" < "archive" < "node2.json.bak".
    EXPECT_EQ(ignored[0].path, dir.path() / "NODE3.JSON");
    EXPECT_NE(ignored[0].why.find("'.JSON'"), std::string::npos) << ignored[0].why;
    EXPECT_EQ(ignored[1].path, dir.path() / "archive");
    EXPECT_NE(ignored[1].why.find("a directory"), std::string::npos) << ignored[1].why;
    EXPECT_EQ(ignored[2].path, dir.path() / "node2.json.bak");
    EXPECT_NE(ignored[2].why.find("does not end in '.json'"), std::string::npos) << ignored[2].why;
}

TEST(KeyDirectory, HostileKeyFilesAreRefusedByName) {
    testing::TempDir dir;
    write(dir.path() / "n.json", R"({"format":"reckon-node-key","node_id":1e400,"key":")" + std::string(kHexA) + "\"}");
    EXPECT_NE(error_of(dir.path()).find("n.json"), std::string::npos);  // before: nlohmann's out_of_range
    write(dir.path() / "n.json", std::string(5000, ' '));
    EXPECT_NE(error_of(dir.path()).find("larger than 4096 bytes"), std::string::npos);
}

TEST(KeyDirectory, AnEmptyDirectoryGivesNoKeys) {
    testing::TempDir dir;
    EXPECT_TRUE(load_key_directory(dir.path()).empty());
}

TEST(KeyDirectory, AFileOthersCanReadIsRefusedByName) {
    testing::TempDir dir;
    write(dir.path() / "a.json", key_json(1, kHexA));
    write(dir.path() / "b.json", key_json(2, kHexB), fs::perms(0644));
    const std::string what = error_of(dir.path());
    EXPECT_NE(what.find("b.json"), std::string::npos) << what;
    EXPECT_NE(what.find("0644"), std::string::npos) << what;
    EXPECT_EQ(what.find(kHexB), std::string::npos) << what;  // never the key
    write(dir.path() / "b.json", key_json(2, kHexB), fs::perms(0660));
    EXPECT_NE(error_of(dir.path()).find("b.json"), std::string::npos);
}

TEST(KeyDirectory, TwoFilesForOneNodeAreRefusedNamingBoth) {
    testing::TempDir dir;
    write(dir.path() / "first.json", key_json(4, kHexA));
    write(dir.path() / "second.json", key_json(4, kHexB));
    const std::string what = error_of(dir.path());
    EXPECT_NE(what.find("first.json"), std::string::npos) << what;
    EXPECT_NE(what.find("second.json"), std::string::npos) << what;
    EXPECT_NE(what.find("node 4"), std::string::npos) << what;
    EXPECT_EQ(what.find(kHexA), std::string::npos) << what;
    EXPECT_EQ(what.find(kHexB), std::string::npos) << what;
}

TEST(KeyDirectory, AFileThatDoesNotParseIsRefusedByName) {
    testing::TempDir dir;
    write(dir.path() / "good.json", key_json(1, kHexA));
    write(dir.path() / "broken.json", "{\"format\":\"reckon-node-key\",\"node_id\":0,\"key\":\"" + std::string(kHexB) + "\"}");
    std::string what = error_of(dir.path());
    EXPECT_NE(what.find("broken.json"), std::string::npos) << what;
    EXPECT_NE(what.find("node_id"), std::string::npos) << what;
    EXPECT_EQ(what.find(kHexB), std::string::npos) << what;
    write(dir.path() / "broken.json", "not json at all");
    what = error_of(dir.path());
    EXPECT_NE(what.find("broken.json"), std::string::npos) << what;
}

TEST(KeyDirectory, NotADirectoryOrADirectoryNamedJsonIsRefused) {
    testing::TempDir dir;
    EXPECT_NE(error_of(dir.path() / "missing").find("not a directory"), std::string::npos);
    fs::create_directory(dir.path() / "odd.json");
    const std::string what = error_of(dir.path());
    EXPECT_NE(what.find("odd.json"), std::string::npos) << what;
}

}  // namespace
}  // namespace reckon::gateway
