#include "node/http_routes.hpp"

#include <boost/beast/http/field.hpp>
#include <boost/beast/http/verb.hpp>
#include <gtest/gtest.h>

namespace reckon::node {
namespace {

namespace http = boost::beast::http;

class FakeNode final : public NodeControl {
public:
    nlohmann::json status() const override { return {{"recording", recording}}; }
    std::string start_recording() override {
        ++starts;
        recording = true;
        return failure;
    }
    std::string stop_recording() override {
        recording = false;
        return {};
    }
    bool recording = false;
    int starts = 0;
    std::string failure;
};

HttpRequest request(http::verb verb, const std::string& target, const std::string& auth = "") {
    HttpRequest req{verb, target, 11};
    if (!auth.empty()) req.set(http::field::authorization, auth);
    return req;
}

TEST(NodeRoutes, StatusIsOpen) {
    FakeNode node;
    const auto res = route_node_request(request(http::verb::get, "/api/status"), node, "secret");
    EXPECT_EQ(res.result(), http::status::ok);
    EXPECT_EQ(nlohmann::json::parse(res.body())["recording"], false);
}

TEST(NodeRoutes, RecordingNeedsTheBearerToken) {
    FakeNode node;
    for (const char* auth : {"", "Bearer wrong", "Bearer secre", "Bearer secretx", "Basic secret", "secret"}) {
        const auto res = route_node_request(request(http::verb::post, "/api/record/start", auth), node, "secret");
        EXPECT_EQ(res.result(), http::status::unauthorized) << auth;
        EXPECT_EQ(res[http::field::www_authenticate], "Bearer");
    }
    EXPECT_EQ(node.starts, 0);
    auto res = route_node_request(request(http::verb::post, "/api/record/start", "Bearer secret"), node, "secret");
    EXPECT_EQ(res.result(), http::status::ok);
    EXPECT_TRUE(node.recording);
    res = route_node_request(request(http::verb::post, "/api/record/stop", "Bearer secret"), node, "secret");
    EXPECT_EQ(res.result(), http::status::ok);
    EXPECT_FALSE(node.recording);
}

TEST(NodeRoutes, NoTokenConfiguredDisablesRecordingControl) {
    FakeNode node;
    const auto res = route_node_request(request(http::verb::post, "/api/record/start", "Bearer "), node, "");
    EXPECT_EQ(res.result(), http::status::forbidden);
    EXPECT_NE(res.body().find("--token"), std::string::npos);
    EXPECT_EQ(node.starts, 0);
}

TEST(NodeRoutes, FailuresAndWrongMethodsAndPaths) {
    FakeNode node;
    node.failure = "cannot create recording /x";
    auto res = route_node_request(request(http::verb::post, "/api/record/start", "Bearer s"), node, "s");
    EXPECT_EQ(res.result(), http::status::internal_server_error);
    EXPECT_NE(res.body().find("/x"), std::string::npos);
    EXPECT_EQ(route_node_request(request(http::verb::get, "/api/record/start", "Bearer s"), node, "s").result(),
              http::status::method_not_allowed);
    EXPECT_EQ(route_node_request(request(http::verb::post, "/api/status"), node, "s").result(),
              http::status::method_not_allowed);
    EXPECT_EQ(route_node_request(request(http::verb::get, "/nope"), node, "s").result(), http::status::not_found);
}

// RFC 7235: the auth scheme is case-insensitive; the token stays exact.
TEST(NodeRoutes, TheBearerSchemeMatchesInAnyCase) {
    FakeNode node;
    for (const char* auth : {"bearer secret", "BEARER secret", "BeArEr secret", "Bearer  secret"}) {
        node.recording = false;
        const auto res = route_node_request(request(http::verb::post, "/api/record/start", auth), node, "secret");
        EXPECT_EQ(res.result(), http::status::ok) << auth;
        EXPECT_TRUE(node.recording) << auth;
    }
    for (const char* auth : {"bearer SECRET", "bearersecret", "bearer", "bearer ", "Bearers secret", "Bear secret"}) {
        const auto res = route_node_request(request(http::verb::post, "/api/record/stop", auth), node, "secret");
        EXPECT_EQ(res.result(), http::status::unauthorized) << auth;
    }
}

// Issue 12: GET /\xff built an error JSON that threw type_error.316 and ended the node.
TEST(NodeRoutes, PathsThatAreNotUtf8AnswerWithValidJson) {
    FakeNode node;
    for (const std::string& target : {std::string("/\xff"), std::string("/api/\xc3"), std::string("/\xed\xa0\x80?x=\xff")}) {
        HttpResponse res;
        ASSERT_NO_THROW(res = route_node_request(request(http::verb::get, target), node, "s")) << target;
        EXPECT_EQ(res.result(), http::status::not_found);
        nlohmann::json j;
        ASSERT_NO_THROW(j = nlohmann::json::parse(res.body())) << res.body();
        EXPECT_NE(j["error"].get<std::string>().find("\xEF\xBF\xBD"), std::string::npos);
    }
    // A status that carries such bytes (a log file name) is answered too.
    class OddStatus final : public NodeControl {
    public:
        nlohmann::json status() const override { return {{"log_file", "/logs/\xff.csv"}}; }
        std::string start_recording() override { return {}; }
        std::string stop_recording() override { return {}; }
    } odd;
    HttpResponse res;
    ASSERT_NO_THROW(res = route_node_request(request(http::verb::get, "/api/status"), odd, "s"));
    EXPECT_EQ(res.result(), http::status::ok);
    EXPECT_TRUE(nlohmann::json::accept(res.body())) << res.body();
}

TEST(NodeRoutes, ErrorResponsesAreJson) {
    const auto req = request(http::verb::post, "/api/record/start");
    const auto res = error_response(req, http::status::payload_too_large, "request body over 16 KiB \xff");
    EXPECT_EQ(res.result(), http::status::payload_too_large);
    EXPECT_EQ(res[http::field::content_type], "application/json");
    EXPECT_NE(nlohmann::json::parse(res.body())["error"].get<std::string>().find("16 KiB"), std::string::npos);
}

}  // namespace
}  // namespace reckon::node
