#pragma once

#include "gateway/api/hub.hpp"
#include "gateway/api/router.hpp"

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/parser.hpp>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>

namespace reckon::gateway {

/// Connections of the listener, read by GET /api/stats on the database thread.
struct ConnectionStats {
    std::atomic<std::uint64_t> open{0};           ///< HTTP sessions now open (WebSocket clients are the hub's)
    std::atomic<std::uint64_t> refused{0};        ///< closed at once: max_connections were open
    std::atomic<std::uint64_t> accept_errors{0};  ///< accept failed (EMFILE, ENFILE...): backed off
};

/// What every HTTP session shares.
struct HttpContext {
    Hub& hub;
    /// Runs a REST request on the database thread and hands the response back (to be posted to
    /// the session's own executor by the caller of this function).
    std::function<void(HttpRequest, std::function<void(HttpResponse)>)> api;
    std::filesystem::path web_root;
    std::size_t ws_queue_limit = 512;
    /// HTTP sessions and WebSocket clients open at once at most; more are closed at accept.
    std::size_t max_connections = 256;
    std::shared_ptr<ConnectionStats> connections = std::make_shared<ConnectionStats>();
};

/// One browser connection: HTTP/1.1 with keep-alive, 30 s timeouts and a 64 KiB body limit;
/// /api/* goes to the router (off the network thread), /ws upgrades to a WebSocketSession, and
/// anything else is a static file of the dashboard. A request that cannot be read (too large,
/// malformed) gets a JSON 4xx and the connection is closed. Counted in ctx.connections->open
/// while it lives.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
public:
    static constexpr std::size_t kBodyLimitBytes = 64 * 1024;

    HttpSession(boost::asio::ip::tcp::socket socket, const HttpContext& ctx);
    ~HttpSession();
    HttpSession(const HttpSession&) = delete;
    HttpSession& operator=(const HttpSession&) = delete;
    void run();

private:
    void read_next();
    void on_read(boost::beast::error_code ec);
    void send(HttpResponse res);
    void send_file(const HttpRequest& req);
    /// Answers a request that could not be read and closes the connection afterwards.
    void refuse(boost::beast::http::status status, std::string_view text);
    void close();
    /// Reads and discards what the client still sends (a refused body) for a short while, so
    /// that closing with unread data does not reset the connection before it reads our answer.
    void drain(std::size_t budget_bytes);

    boost::beast::tcp_stream stream_;
    boost::beast::flat_buffer buffer_;
    std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
    const HttpContext& ctx_;
    /// Its own share of the counters: a session still queued when the io_context shuts down is
    /// destroyed after the GatewayApp that owns ctx_, and its destructor must not reach through it.
    std::shared_ptr<ConnectionStats> connections_;
    bool drain_on_close_ = false;
};

}  // namespace reckon::gateway
