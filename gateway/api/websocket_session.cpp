#include "gateway/api/websocket_session.hpp"

#include <boost/asio/buffer.hpp>
#include <boost/asio/dispatch.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/websocket/error.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

namespace reckon::gateway {

namespace beast = boost::beast;
namespace websocket = beast::websocket;

WebSocketSession::WebSocketSession(boost::asio::ip::tcp::socket socket, Hub::Ticket ticket, std::size_t queue_limit,
                                   std::chrono::seconds idle_timeout)
    : ws_(std::move(socket)),
      ticket_(std::move(ticket)),
      queue_limit_(queue_limit == 0 ? 1 : queue_limit),
      idle_timeout_(idle_timeout) {
    auto& sock = beast::get_lowest_layer(ws_).socket();
    beast::error_code ec;
    // Each fix goes out at once: without this, Nagle holds a message until the client has
    // acknowledged the one before, which its delayed ACK puts off by up to 40-200 ms.
    sock.set_option(boost::asio::ip::tcp::no_delay(true), ec);
    sock.set_option(boost::asio::socket_base::send_buffer_size(kSendBufferBytes), ec);
}

WebSocketSession::~WebSocketSession() {
    if (joined_) ticket_.leave(this);
}

void WebSocketSession::run(beast::http::request<beast::http::string_body> req) {
    // The HTTP timeout no longer applies; websocket pings keep idle dashboards honest.
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.idle_timeout = idle_timeout_;
    timeouts.keep_alive_pings = true;
    ws_.set_option(timeouts);
    ws_.read_message_max(kMaxClientMessageBytes);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
}

void WebSocketSession::on_accept(beast::error_code ec) {
    if (ec) return;
    ticket_.join(this);
    joined_ = true;
    read_next();
}

void WebSocketSession::read_next() {
    // The feed is one-way, but reading is how a close, a dead peer or an oversized message is
    // noticed (and how pongs come back).
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
        if (ec) return self->fail(ec);
        self->buffer_.consume(self->buffer_.size());
        self->read_next();
    });
}

void WebSocketSession::fail(beast::error_code ec) {
    // Beast has already failed the connection (a close frame with 1009 for a message too big,
    // the socket closed on a timeout); what is left is to leave the hub and count why, once.
    // The timeout reaches whichever of the read and a stalled write completes first.
    if (closed_) return;
    closed_ = true;
    if (ec == websocket::error::message_too_big) {
        ticket_.counters().oversize_closed.fetch_add(1, std::memory_order_relaxed);
    } else if (ec == beast::error::timeout) {
        ticket_.counters().unresponsive_closed.fetch_add(1, std::memory_order_relaxed);
    }
    if (joined_) ticket_.leave(this);
    joined_ = false;
    // Nothing more will be written; free the backlog now (the front may be in a write still).
    if (queue_.size() > 1) queue_.erase(queue_.begin() + 1, queue_.end());
    queued_.store(queue_.size(), std::memory_order_relaxed);
}

void WebSocketSession::deliver(std::shared_ptr<const std::string> message) {
    // The hub calls on the network thread, which runs the socket's executor: this runs inline.
    boost::asio::dispatch(ws_.get_executor(), [self = shared_from_this(), message = std::move(message)]() mutable {
        if (self->closed_) return;
        const bool idle = self->queue_.empty();
        self->queue_.push_back(std::move(message));
        if (self->queue_.size() > self->queue_limit_) {
            // Keep the message being written (the front) and drop the oldest that waits.
            self->queue_.erase(self->queue_.begin() + 1);
            self->dropped_.fetch_add(1, std::memory_order_relaxed);
            self->ticket_.counters().dropped.fetch_add(1, std::memory_order_relaxed);
        }
        self->queued_.store(self->queue_.size(), std::memory_order_relaxed);
        if (idle) self->write_next();
    });
}

ClientQueueState WebSocketSession::queue_state() const {
    return {ticket_.id(), queued_.load(std::memory_order_relaxed), dropped_.load(std::memory_order_relaxed)};
}

void WebSocketSession::write_next() {
    ws_.text(true);
    ws_.async_write(boost::asio::buffer(*queue_.front()), [self = shared_from_this()](beast::error_code ec, std::size_t) {
        if (ec) {
            self->fail(ec);
            self->queue_.clear();
            self->queued_.store(0, std::memory_order_relaxed);
            return;
        }
        self->queue_.pop_front();
        self->queued_.store(self->queue_.size(), std::memory_order_relaxed);
        if (!self->queue_.empty() && !self->closed_) self->write_next();
    });
}

}  // namespace reckon::gateway
