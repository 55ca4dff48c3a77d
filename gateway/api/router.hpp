#pragma once

#include "gateway/command_book.hpp"
#include "gateway/ingest_stats.hpp"
#include "gateway/node_status.hpp"
#include "gateway/store/store.hpp"

#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>

namespace reckon::gateway {

using HttpRequest = boost::beast::http::request<boost::beast::http::string_body>;
using HttpResponse = boost::beast::http::response<boost::beast::http::string_body>;

/// A JSON error answer {"error": message} (bytes of `message` that are not UTF-8 replaced).
HttpResponse api_error(const HttpRequest& req, boost::beast::http::status status, const std::string& message);

/// The REST API as a function of the request: no sockets, so it is tested directly. Runs on the
/// database thread, which owns the Store and the CommandBook.
class ApiRouter {
public:
    /// `extra_stats` adds live figures (WebSocket clients, uptime) to GET /api/stats.
    ApiRouter(Store& store, CommandBook& commands, const IngestStats& stats, const NodeStatusBook& status,
              std::function<nlohmann::json()> extra_stats = {})
        : store_(store), commands_(commands), stats_(stats), status_(status), extra_stats_(std::move(extra_stats)) {}

    /// Answers any request whose path starts with /api/. `now_ms` stamps queued commands.
    HttpResponse handle(const HttpRequest& req, std::int64_t now_ms);

private:
    HttpResponse command(const HttpRequest& req, std::uint16_t node_id, std::int64_t now_ms);

    Store& store_;
    CommandBook& commands_;
    const IngestStats& stats_;
    const NodeStatusBook& status_;
    std::function<nlohmann::json()> extra_stats_;
};

}  // namespace reckon::gateway
