#pragma once

#include "common/config/host_port.hpp"
#include "gateway/api/http_session.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include <chrono>

namespace reckon::gateway {

/// Accepts browser connections and hands each to an HttpSession. Bounded: with
/// ctx.max_connections open (HTTP sessions and WebSocket clients), a new connection is accepted
/// and closed at once (counted as refused), so the backlog never fills with connections nobody
/// serves. A failed accept (EMFILE/ENFILE when descriptors run out) is counted and waits
/// kAcceptBackoff before the next, instead of retrying in a loop that spins a core.
class Listener {
public:
    static constexpr std::chrono::milliseconds kAcceptBackoff{100};

    /// Binds `where` (port 0: any free port); throws boost::system::system_error.
    Listener(boost::asio::io_context& io, const HostPort& where, const HttpContext& ctx);
    void stop();
    boost::asio::ip::tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }

private:
    void accept_next();
    void on_accept(boost::system::error_code ec, boost::asio::ip::tcp::socket socket);
    boost::asio::io_context& io_;
    boost::asio::ip::tcp::acceptor acceptor_;
    boost::asio::steady_timer backoff_;
    const HttpContext& ctx_;
};

}  // namespace reckon::gateway
