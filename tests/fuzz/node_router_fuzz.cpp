// libFuzzer target for the node's HTTP routes (issue 12). The input is a raw HTTP request,
// parsed by Beast's request_parser with the node server's body limit and then given to
// route_node_request with a fake NodeControl and a token. Aborts if anything throws out, if the
// status is outside 200..599 or the body is not valid JSON (which includes valid UTF-8), or if
// the recording changed without the exact token.
#include "tests/fuzz/fuzz_http_request.hpp"
#include "node/http_routes.hpp"
#include "node/http_server.hpp"

#include <boost/asio/buffer.hpp>
#include <boost/beast/core/string.hpp>
#include <boost/beast/http/field.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/http/verb.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

namespace http = boost::beast::http;
using namespace reckon::node;

constexpr const char* kToken = "secret";

void require(bool ok) {
    if (!ok) std::abort();
}

class FakeNode final : public NodeControl {
public:
    nlohmann::json status() const override {
        // A name with a byte that is not UTF-8, as a log file's could be.
        return {{"node_id", 1}, {"recording", recording}, {"log_file", recording ? "/logs/\xff.csv" : ""}};
    }
    std::string start_recording() override {
        recording = true;
        return {};
    }
    std::string stop_recording() override {
        const bool was = recording;
        recording = false;
        return was ? std::string() : std::string("not recording \xc3");
    }
    bool recording = false;
};

// Whether the request carries the exact token under the Bearer scheme in some case.
bool has_token(const HttpRequest& req) {
    std::string_view auth = req[http::field::authorization];
    if (auth.size() < 7 || !boost::beast::iequals(auth.substr(0, 6), "bearer") || auth[6] != ' ') return false;
    auth.remove_prefix(6);
    while (!auth.empty() && auth.front() == ' ') auth.remove_prefix(1);
    return auth == kToken;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto parsed = reckon::fuzz::parse_http_request(data, size, HttpServer::kBodyLimitBytes);
    if (!parsed) return 0;  // the server answers 4xx without routing it
    const HttpRequest& req = *parsed;
    FakeNode node;
    // Start from either state, so that both start and stop are reached.
    node.recording = size % 2 == 1;
    const bool before = node.recording;
    try {
        const HttpResponse res = route_node_request(req, node, kToken);
        const unsigned status = res.result_int();
        require(status >= 200 && status <= 599);
        require(nlohmann::json::accept(res.body()));
        if (node.recording != before) require(has_token(req) && req.method() == http::verb::post);
        const HttpResponse err = error_response(req, http::status::payload_too_large, std::string(req.target()));
        require(nlohmann::json::accept(err.body()));
    } catch (...) {
        std::abort();
    }
    return 0;
}
