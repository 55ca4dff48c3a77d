#pragma once

#include "common/config/host_port.hpp"
#include "node/http_routes.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

namespace reckon::node {

/// A small Beast HTTP/1.1 server for the node's trigger API: keep-alive, 30 s idle timeout,
/// 16 KiB request body limit (413 beyond it: the API takes no large bodies). Handlers run on the
/// io_context thread; a handler that throws answers 500, a malformed request 400. At most
/// `max_connections` are open at once: more are accepted and closed at once (refused), and a
/// failed accept (descriptors used up) waits kAcceptBackoff before the next instead of spinning.
class HttpServer {
public:
    using Handler = std::function<HttpResponse(const HttpRequest&)>;
    static constexpr std::size_t kBodyLimitBytes = 16 * 1024;
    static constexpr std::chrono::milliseconds kAcceptBackoff{100};

    struct ConnectionStats {
        std::uint64_t open = 0;
        std::uint64_t refused = 0;
        std::uint64_t accept_errors = 0;
    };

    /// Binds `where` (port 0: any free port); throws boost::system::system_error naming nothing
    /// more than the OS does, so the caller adds the address to the message.
    HttpServer(boost::asio::io_context& io, const HostPort& where, Handler handler, std::size_t max_connections = 256);
    void stop();
    boost::asio::ip::tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }
    ConnectionStats connection_stats() const;

    /// What the sessions share with the server (they may outlive it by a moment).
    struct Shared {
        Handler handler;
        std::atomic<std::uint64_t> open{0};
        std::atomic<std::uint64_t> refused{0};
        std::atomic<std::uint64_t> accept_errors{0};
    };

private:
    void accept_next();
    boost::asio::io_context& io_;
    boost::asio::ip::tcp::acceptor acceptor_;
    boost::asio::steady_timer backoff_;
    std::shared_ptr<Shared> shared_;
    std::size_t max_connections_;
};

}  // namespace reckon::node
