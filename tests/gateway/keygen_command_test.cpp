// `reckon-gateway keygen` in-process: writes a parseable owner-only key file, never overwrites,
// never prints the key, and refuses bad flags with exit 2.
#include "gateway/commands/keygen_command.hpp"

#include "common/wire/key_file.hpp"
#include "gateway/analysis/text_file.hpp"

#include "command_runner.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

namespace reckon::gateway {
namespace {

using testing::Outcome;

Outcome keygen(std::vector<std::string> args) { return testing::run_command<KeygenCommand>("keygen", std::move(args)); }

std::filesystem::path scratch_dir() {
    return std::filesystem::temp_directory_path() / ("reckon-keygen-" + std::to_string(::getpid()));
}

std::filesystem::path scratch(const std::string& name) {
    std::filesystem::create_directories(scratch_dir());
    const auto p = scratch_dir() / name;
    std::filesystem::remove(p);
    return p;
}

/// Every test leaves no key files behind.
class KeygenCommandTest : public ::testing::Test {
protected:
    void TearDown() override { std::filesystem::remove_all(scratch_dir()); }
};

TEST_F(KeygenCommandTest, WritesAnOwnerOnlyKeyFile) {
    const auto file = scratch("node7.key");
    const Outcome o = keygen({"--node-id", "7", "--output", file.string()});
    ASSERT_EQ(o.status, 0) << o.err;
    const auto perms = std::filesystem::status(file).permissions();
    EXPECT_FALSE(wire::key_file_permission_problem(perms));
    EXPECT_EQ(perms & std::filesystem::perms::mask, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
    const std::string text = read_text_file(file.string());
    const wire::NodeKey k = wire::parse_key_file(text);
    EXPECT_EQ(k.node_id, 7);
    EXPECT_EQ(o.out.find(wire::key_to_hex(k.key)), std::string::npos);  // the key is never printed
    EXPECT_NE(o.out.find("node 7"), std::string::npos);
    // A second key differs (randomness, not a constant) and goes to its own file.
    const auto file2 = scratch("node7b.key");
    ASSERT_EQ(keygen({"--node-id", "7", "--output", file2.string()}).status, 0);
    EXPECT_NE(wire::parse_key_file(read_text_file(file2.string())).key, k.key);
}

TEST_F(KeygenCommandTest, NeverOverwrites) {
    const auto file = scratch("existing.key");
    ASSERT_EQ(keygen({"--node-id", "3", "--output", file.string()}).status, 0);
    const std::string before = read_text_file(file.string());
    const Outcome o = keygen({"--node-id", "3", "--output", file.string()});
    EXPECT_EQ(o.status, 1);
    EXPECT_NE(o.err.find("never overwritten"), std::string::npos) << o.err;
    EXPECT_EQ(read_text_file(file.string()), before);
    const Outcome nodir = keygen({"--node-id", "3", "--output", (file.parent_path() / "no" / "such.key").string()});
    EXPECT_EQ(nodir.status, 1);
    EXPECT_NE(nodir.err.find("--output"), std::string::npos);
}

TEST_F(KeygenCommandTest, UsageErrorsNameTheFlag) {
    const auto file = scratch("unused.key");
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--output", file.string()}, "--node-id is required"},
        {{"--node-id", "0", "--output", file.string()}, "--node-id '0'"},
        {{"--node-id", "65536", "--output", file.string()}, "--node-id '65536'"},
        {{"--node-id", "7x", "--output", file.string()}, "--node-id '7x'"},
        {{"--node-id", "7"}, "--output is required"},
    };
    for (const auto& [args, fragment] : cases) {
        const Outcome o = keygen(args);
        EXPECT_EQ(o.status, 2) << fragment;
        EXPECT_NE(o.err.find(fragment), std::string::npos) << o.err;
    }
    EXPECT_FALSE(std::filesystem::exists(file));
}

}  // namespace
}  // namespace reckon::gateway
