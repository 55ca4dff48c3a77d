#pragma once

#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <nlohmann/json.hpp>

#include <string>

namespace reckon::node {

using HttpRequest = boost::beast::http::request<boost::beast::http::string_body>;
using HttpResponse = boost::beast::http::response<boost::beast::http::string_body>;

/// What the HTTP trigger can see and do on the node.
class NodeControl {
public:
    virtual ~NodeControl() = default;
    virtual nlohmann::json status() const = 0;
    /// Starts a recording (a new track and a new raw log). Returns an error text, empty on success.
    virtual std::string start_recording() = 0;
    virtual std::string stop_recording() = 0;
};

/// A JSON error answer {"error": message} (bytes of `message` that are not UTF-8 replaced).
HttpResponse error_response(const HttpRequest& req, boost::beast::http::status status, const std::string& message);

/// The node's REST routes, as a pure function of the request (no sockets), so they are tested
/// directly: GET /api/status; POST /api/record/start and /api/record/stop with
/// "Authorization: Bearer <token>" (the scheme in any case). An empty `token` disables the recording endpoints (403).
HttpResponse route_node_request(const HttpRequest& req, NodeControl& node, const std::string& token);

}  // namespace reckon::node
