#include "gateway/api/listener.hpp"

namespace reckon::gateway {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

Listener::Listener(asio::io_context& io, const HostPort& where, const HttpContext& ctx)
    : io_(io), acceptor_(io), backoff_(io), ctx_(ctx) {
    tcp::resolver resolver(io);
    const tcp::endpoint ep = *resolver.resolve(where.host, std::to_string(where.port)).begin();
    acceptor_.open(ep.protocol());
    acceptor_.set_option(asio::socket_base::reuse_address(true));
    acceptor_.bind(ep);
    acceptor_.listen(asio::socket_base::max_listen_connections);
    accept_next();
}

void Listener::stop() {
    boost::system::error_code ec;
    acceptor_.close(ec);
    backoff_.cancel();
}

void Listener::accept_next() {
    acceptor_.async_accept(io_, [this](boost::system::error_code ec, tcp::socket socket) {
        on_accept(ec, std::move(socket));
    });
}

void Listener::on_accept(boost::system::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
    ConnectionStats& stats = *ctx_.connections;
    if (ec) {
        // The connection stays in the backlog: accepting again at once would fail at once, for
        // as long as the descriptors stay used up. Wait, then try again.
        stats.accept_errors.fetch_add(1, std::memory_order_relaxed);
        backoff_.expires_after(kAcceptBackoff);
        backoff_.async_wait([this](boost::system::error_code wait_ec) {
            if (!wait_ec && acceptor_.is_open()) accept_next();
        });
        return;
    }
    const std::size_t open = stats.open.load(std::memory_order_relaxed) + ctx_.hub.size();
    if (open >= ctx_.max_connections) {
        stats.refused.fetch_add(1, std::memory_order_relaxed);
        boost::system::error_code close_ec;
        socket.close(close_ec);
    } else {
        std::make_shared<HttpSession>(std::move(socket), ctx_)->run();
    }
    accept_next();
}

}  // namespace reckon::gateway
