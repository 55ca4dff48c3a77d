#include "node/http_routes.hpp"

#include <boost/beast/core/string.hpp>
#include <boost/beast/http/field.hpp>
#include <boost/beast/http/verb.hpp>

#include <openssl/crypto.h>

#include <optional>
#include <string_view>

namespace reckon::node {
namespace http = boost::beast::http;

namespace {

HttpResponse json_response(const HttpRequest& req, http::status status, const nlohmann::json& body) {
    HttpResponse res{status, req.version()};
    res.set(http::field::content_type, "application/json");
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(req.keep_alive());
    // The path is quoted in errors and may hold bytes that are not UTF-8: replaced, never thrown.
    res.body() = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    res.prepare_payload();
    return res;
}

HttpResponse error(const HttpRequest& req, http::status status, const std::string& message) {
    return json_response(req, status, {{"error", message}});
}

// The credentials of "Authorization: Bearer <token>", the scheme in any case (RFC 7235: schemes
// are case-insensitive) and one or more spaces after it; nullopt for another scheme.
std::optional<std::string_view> bearer_credentials(std::string_view auth) {
    constexpr std::string_view scheme = "Bearer";
    if (auth.size() <= scheme.size() || !boost::beast::iequals(auth.substr(0, scheme.size()), scheme) ||
        auth[scheme.size()] != ' ') {
        return std::nullopt;
    }
    auth.remove_prefix(scheme.size());
    while (!auth.empty() && auth.front() == ' ') auth.remove_prefix(1);
    return auth;
}

// Compares in constant time, so response timing does not reveal how much of a guess was right.
bool token_matches(std::string_view given, const std::string& token) {
    return given.size() == token.size() && CRYPTO_memcmp(given.data(), token.data(), token.size()) == 0;
}

}  // namespace

HttpResponse error_response(const HttpRequest& req, http::status status, const std::string& message) {
    return error(req, status, message);
}

HttpResponse route_node_request(const HttpRequest& req, NodeControl& node, const std::string& token) {
    const std::string_view target = req.target();
    const std::string_view path = target.substr(0, target.find('?'));
    if (path == "/api/status") {
        if (req.method() != http::verb::get) return error(req, http::status::method_not_allowed, "use GET");
        return json_response(req, http::status::ok, node.status());
    }
    if (path == "/api/record/start" || path == "/api/record/stop") {
        if (req.method() != http::verb::post) return error(req, http::status::method_not_allowed, "use POST");
        if (token.empty()) {
            return error(req, http::status::forbidden, "recording control is disabled: start the node with --token");
        }
        const auto credentials = bearer_credentials(req[http::field::authorization]);
        if (!credentials || !token_matches(*credentials, token)) {
            auto res = error(req, http::status::unauthorized, "missing or wrong bearer token");
            res.set(http::field::www_authenticate, "Bearer");
            return res;
        }
        const std::string failure = path == "/api/record/start" ? node.start_recording() : node.stop_recording();
        if (!failure.empty()) return error(req, http::status::internal_server_error, failure);
        return json_response(req, http::status::ok, node.status());
    }
    return error(req, http::status::not_found, "no such endpoint: " + std::string(path));
}

}  // namespace reckon::node
