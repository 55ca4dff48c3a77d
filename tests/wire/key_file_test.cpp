// Node key files: the documented format round-trips, every kind of bad file is refused with a
// message naming the problem (and never the key), and only owner-only permissions pass.
#include "common/wire/key_file.hpp"

#include "wire_test_util.hpp"

#include <gtest/gtest.h>

namespace reckon::wire {
namespace {

void expect_refused(const std::string& text, const std::string& fragment) {
    try {
        parse_key_file(text);
        ADD_FAILURE() << "accepted: " << text;
    } catch (const KeyFileError& e) {
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
}

TEST(KeyFile, DocumentedExampleRoundTrips) {
    const std::string text = R"({"format":"reckon-node-key","node_id":7,"key":"000102030405060708090a0b0c0d0e0f"})" "\n";
    const NodeKey k = parse_key_file(text);
    EXPECT_EQ(k.node_id, 7);
    EXPECT_EQ(k.key, testing::test_key());
    EXPECT_EQ(format_key_file(k), text);
    EXPECT_EQ(parse_key_file(R"({"key":"000102030405060708090A0B0C0D0E0F","node_id":65535,"format":"reckon-node-key"})").node_id, 65535);
}

TEST(KeyFile, RefusesBadFilesWithClearMessages) {
    const std::string good_key = "\"key\":\"000102030405060708090a0b0c0d0e0f\"";
    expect_refused("not json", "not JSON");
    expect_refused("[1,2]", "JSON object");
    expect_refused(R"({"node_id":7,)" + good_key + "}", "format");
    expect_refused(R"({"format":"other","node_id":7,)" + good_key + "}", "format");
    expect_refused(R"({"format":"reckon-node-key",)" + good_key + "}", "node_id");
    expect_refused(R"({"format":"reckon-node-key","node_id":"7",)" + good_key + "}", "node_id");
    expect_refused(R"({"format":"reckon-node-key","node_id":0,)" + good_key + "}", "outside 1..65535");
    expect_refused(R"({"format":"reckon-node-key","node_id":65536,)" + good_key + "}", "outside 1..65535");
    expect_refused(R"({"format":"reckon-node-key","node_id":7})", "\"key\"");
    expect_refused(R"({"format":"reckon-node-key","node_id":7,"key":"0001"})", "got 4 characters");
    expect_refused(R"({"format":"reckon-node-key","node_id":7,"key":"zz0102030405060708090a0b0c0d0e0f"})", "not all hex");
    expect_refused(R"({"format":"reckon-node-key","node_id":7,"key":"00000000000000000000000000000000"})", "all zeros");
    expect_refused(R"({"format":"reckon-node-key","node_id":7,)" + good_key + R"(,"nodeid":8})", "unknown field \"nodeid\"");
}

TEST(KeyFile, MessagesNeverContainTheKey) {
    try {
        parse_key_file(R"({"format":"reckon-node-key","node_id":0,"key":"a1b2c3d4e5f60718293a4b5c6d7e8f90"})");
        FAIL();
    } catch (const KeyFileError& e) {
        EXPECT_EQ(std::string(e.what()).find("a1b2c3"), std::string::npos);
    }
}

TEST(KeyFile, HostileTextIsAKeyFileErrorNeverAnotherException) {
    const std::string key = R"("key":"a1b2c3d4e5f60718293a4b5c6d7e8f90")";
    // Before: 1e400 threw nlohmann's out_of_range, past every handler that expects KeyFileError.
    EXPECT_THROW(parse_key_file(R"({"format":"reckon-node-key","node_id":1e400,)" + key + "}"), KeyFileError);
    // Before: the second node_id silently won.
    try {
        parse_key_file(R"({"format":"reckon-node-key","node_id":2,"node_id":3,)" + key + "}");
        FAIL() << "a repeated field was accepted";
    } catch (const KeyFileError& e) {
        EXPECT_NE(std::string(e.what()).find("'node_id' appears twice"), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).find("a1b2c3"), std::string::npos);
    }
    EXPECT_THROW(parse_key_file(std::string(10000, '[') + std::string(10000, ']')), KeyFileError);
    EXPECT_THROW(parse_key_file("{\"format\":\"reckon-node-key\xff\",\"node_id\":2," + key + "}"), KeyFileError);
    EXPECT_THROW(parse_key_file(R"({"format":"reckon-node-key","node_id":18446744073709551615,)" + key + "}"), KeyFileError);
    // An unknown field's name is quoted short and escaped.
    try {
        parse_key_file("{\"" + std::string(5000, 'x') + "\\u001b\": 1}");
        FAIL();
    } catch (const KeyFileError& e) {
        EXPECT_LT(std::string(e.what()).size(), 200u) << e.what();
    }
}

TEST(KeyFile, OnlyOwnerOnlyPermissionsPass) {
    using std::filesystem::perms;
    EXPECT_FALSE(key_file_permission_problem(perms::owner_read | perms::owner_write));
    EXPECT_FALSE(key_file_permission_problem(perms::owner_read));
    const auto group = key_file_permission_problem(perms::owner_read | perms::owner_write | perms::group_read);
    ASSERT_TRUE(group);
    EXPECT_NE(group->find("0640"), std::string::npos);
    EXPECT_TRUE(key_file_permission_problem(perms::owner_read | perms::others_write));
    EXPECT_TRUE(key_file_permission_problem(perms::owner_write));
}

}  // namespace
}  // namespace reckon::wire
