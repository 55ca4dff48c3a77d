#pragma once

#include "gateway/api/hub.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/websocket/stream.hpp>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

namespace reckon::gateway {

/// One dashboard's live feed. Messages wait in a bounded queue: when it is full the oldest
/// waiting message is dropped, so a stalled browser costs a fixed amount of memory and never
/// delays the others. The feed is one-way: a client message over kMaxClientMessageBytes closes
/// the connection (code 1009).
class WebSocketSession final : public Subscriber, public std::enable_shared_from_this<WebSocketSession> {
public:
    /// Clients have nothing to send; this leaves room for a small message of a future version.
    static constexpr std::size_t kMaxClientMessageBytes = 4096;
    /// SO_SNDBUF: what the kernel may hold for one client on top of its queue (Linux doubles it
    /// for its bookkeeping). Fixed instead of autotuned up to tcp_wmem's 4 MiB, so a stalled
    /// client pins little and its backlog is dropped from our queue, oldest first.
    static constexpr int kSendBufferBytes = 64 * 1024;

    /// `queue_limit`: messages waiting beyond it drop the oldest waiting one; `idle_timeout`:
    /// HubLimits::idle_timeout.
    WebSocketSession(boost::asio::ip::tcp::socket socket, Hub::Ticket ticket, std::size_t queue_limit,
                     std::chrono::seconds idle_timeout);
    ~WebSocketSession() override;

    /// Completes the upgrade that `req` asked for, then joins the hub.
    void run(boost::beast::http::request<boost::beast::http::string_body> req);
    void deliver(std::shared_ptr<const std::string> message) override;
    ClientQueueState queue_state() const override;

    std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

private:
    void on_accept(boost::beast::error_code ec);
    void read_next();
    /// The connection has failed or closed: leave the hub, count why, free the backlog.
    void fail(boost::beast::error_code ec);
    void write_next();

    boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
    boost::beast::flat_buffer buffer_;
    Hub::Ticket ticket_;
    std::size_t queue_limit_;
    std::chrono::seconds idle_timeout_;
    std::deque<std::shared_ptr<const std::string>> queue_;
    bool joined_ = false;
    bool closed_ = false;
    // Read by /api/stats from the database thread.
    std::atomic<std::size_t> queued_{0};
    std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace reckon::gateway
