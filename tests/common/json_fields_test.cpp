#include "common/config/json_fields.hpp"

#include <gtest/gtest.h>

namespace reckon {
namespace {

template <typename F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

TEST(JsonFields, ReadsTypedValues) {
    const auto j = parse_json_config(R"({"a": "x", "b": 2.5, "c": 3, "d": true})", "test");
    const JsonFields f(j, "test");
    EXPECT_EQ(f.string("a"), "x");
    EXPECT_EQ(f.number("b"), 2.5);
    EXPECT_EQ(f.integer("c"), 3);
    EXPECT_TRUE(f.boolean("d"));
    EXPECT_NO_THROW(f.allow_only({"a", "b", "c", "d"}));
}

TEST(JsonFields, ErrorsNameSourceAndKey) {
    const auto j = parse_json_config(R"({"rate_hz": "fast", "typo": 1})", "config file n.json");
    const JsonFields f(j, "config file n.json");
    EXPECT_NE(error_of([&] { f.number("rate_hz"); }).find("'rate_hz' must be a number"), std::string::npos);
    EXPECT_NE(error_of([&] { f.allow_only({"rate_hz"}); }).find("unknown key 'typo'"), std::string::npos);
    EXPECT_EQ(error_of([&] { f.integer("typo"); }), "");  // 1 is an integer: no error
    EXPECT_NE(error_of([] { parse_json_config("{nope", "config file x.json"); }).find("config file x.json"),
              std::string::npos);
    EXPECT_NE(error_of([] { JsonFields(nlohmann::json::array(), "cfg"); }).find("expected a JSON object"),
              std::string::npos);
}

TEST(JsonFields, HostileTextAndValuesAreConfigErrors) {
    EXPECT_NE(error_of([] { parse_json_config(R"({"a": 1e400})", "cfg"); }).find("cfg: a number is out of range"),
              std::string::npos);
    EXPECT_NE(error_of([] { parse_json_config(R"({"a": 1, "b": {"c": 1, "c": 2}})", "cfg"); }).find("key 'c' appears twice"),
              std::string::npos);
    EXPECT_EQ(error_of([] { parse_json_config(R"([{"c": 1}, {"c": 2}])", "cfg"); }), "");  // separate objects
    EXPECT_NE(error_of([] { parse_json_config(std::string(33, '[') + std::string(33, ']'), "cfg"); }).find("deeper"),
              std::string::npos);
    EXPECT_EQ(error_of([] { parse_json_config(std::string(32, '[') + std::string(32, ']'), "cfg"); }), "");
    const auto j = parse_json_config(R"({"big": 18446744073709551615, "wide": 4294967296, "nul": "a\u0000b"})", "cfg");
    const JsonFields f(j, "cfg");
    EXPECT_NE(error_of([&] { f.integer("big"); }).find("'big'"), std::string::npos);
    EXPECT_NE(error_of([&] { f.int_integer("wide"); }).find("'wide' must be an integer in"), std::string::npos);
    EXPECT_EQ(f.integer("wide", 0, 1LL << 40), 4294967296LL);
    EXPECT_NE(error_of([&] { f.string("nul"); }).find("without NUL"), std::string::npos);
    EXPECT_EQ(message_excerpt("a\x1b[2J", 64), "a\\x1B[2J");
    EXPECT_EQ(message_excerpt(std::string(100, 'x'), 4), "xxxx...");
}

}  // namespace
}  // namespace reckon
