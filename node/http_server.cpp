#include "node/http_server.hpp"

#include <boost/asio/ip/address.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/write.hpp>

#include <optional>
#include <string>

namespace reckon::node {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {

// Whether a read error says the client sent something we can answer (a limit, a malformed
// request) rather than that the connection ended or timed out.
bool answerable(const beast::error_code& ec) {
    if (ec.category() != http::make_error_code(http::error::bad_target).category()) return false;
    return ec != http::error::end_of_stream && ec != http::error::partial_message;
}

class Session : public std::enable_shared_from_this<Session> {
public:
    Session(tcp::socket socket, std::shared_ptr<HttpServer::Shared> shared)
        : stream_(std::move(socket)), shared_(std::move(shared)) {
        shared_->open.fetch_add(1, std::memory_order_relaxed);
    }
    ~Session() { shared_->open.fetch_sub(1, std::memory_order_relaxed); }
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    void read_next() {
        parser_.emplace();
        parser_->body_limit(HttpServer::kBodyLimitBytes);
        stream_.expires_after(std::chrono::seconds(30));
        http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
            self->on_read(ec);
        });
    }

private:
    void on_read(beast::error_code ec) {
        if (ec == http::error::body_limit) {
            return refuse(http::status::payload_too_large,
                          "request body over " + std::to_string(HttpServer::kBodyLimitBytes / 1024) + " KiB");
        }
        if (ec == http::error::header_limit) return refuse(http::status::request_header_fields_too_large, "request header over 8 KiB");
        if (ec && answerable(ec)) return refuse(http::status::bad_request, "malformed HTTP request: " + ec.message());
        if (ec) return close();  // timeout, or the client closed
        send(answer(parser_->get()));
    }

    // The handler's answer; whatever it throws is this request's 500, never the node's end.
    HttpResponse answer(const HttpRequest& req) {
        try {
            return shared_->handler(req);
        } catch (const std::exception& e) {
            return error_response(req, http::status::internal_server_error, std::string("internal error: ") + e.what());
        } catch (...) {
            return error_response(req, http::status::internal_server_error, "internal error");
        }
    }

    // Answers a request that could not be read; its rest is unread, so the connection ends.
    void refuse(http::status status, const std::string& text) {
        HttpResponse res = error_response(parser_->get(), status, text);
        res.keep_alive(false);
        drain_on_close_ = true;
        send(std::move(res));
    }

    void send(HttpResponse response) {
        auto res = std::make_shared<HttpResponse>(std::move(response));
        http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code wec, std::size_t) {
            if (wec || !res->keep_alive()) return self->close();
            self->read_next();
        });
    }

    void close() {
        beast::error_code ec;
        stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
        if (drain_on_close_) {
            // Closing with unread bytes resets the connection, which can discard our answer
            // before the client reads it: read what it still sends for a moment first.
            drain_on_close_ = false;
            stream_.expires_after(std::chrono::seconds(2));
            drain(1024 * 1024);
        }
    }

    void drain(std::size_t budget_bytes) {
        stream_.async_read_some(buffer_.prepare(16 * 1024), [self = shared_from_this(), budget_bytes](beast::error_code ec,
                                                                                                      std::size_t n) {
            if (ec || n >= budget_bytes) return;  // the socket closes with the session
            self->drain(budget_bytes - n);
        });
    }

    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    std::optional<http::request_parser<http::string_body>> parser_;
    std::shared_ptr<HttpServer::Shared> shared_;
    bool drain_on_close_ = false;
};

}  // namespace

HttpServer::HttpServer(asio::io_context& io, const HostPort& where, Handler handler, std::size_t max_connections)
    : io_(io), acceptor_(io), backoff_(io), shared_(std::make_shared<Shared>()), max_connections_(max_connections) {
    shared_->handler = std::move(handler);
    tcp::resolver resolver(io);
    const tcp::endpoint ep = *resolver.resolve(where.host, std::to_string(where.port)).begin();
    acceptor_.open(ep.protocol());
    acceptor_.set_option(asio::socket_base::reuse_address(true));
    acceptor_.bind(ep);
    acceptor_.listen();
    accept_next();
}

void HttpServer::stop() {
    beast::error_code ec;
    acceptor_.close(ec);
    backoff_.cancel();
}

HttpServer::ConnectionStats HttpServer::connection_stats() const {
    return {shared_->open.load(), shared_->refused.load(), shared_->accept_errors.load()};
}

void HttpServer::accept_next() {
    acceptor_.async_accept(io_, [this](beast::error_code ec, tcp::socket socket) {
        if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
        if (ec) {
            // The connection stays in the backlog while descriptors are used up: retrying at once
            // would fail at once, forever. Wait, then try again.
            shared_->accept_errors.fetch_add(1, std::memory_order_relaxed);
            backoff_.expires_after(kAcceptBackoff);
            backoff_.async_wait([this](beast::error_code wait_ec) {
                if (!wait_ec && acceptor_.is_open()) accept_next();
            });
            return;
        }
        if (shared_->open.load(std::memory_order_relaxed) >= max_connections_) {
            shared_->refused.fetch_add(1, std::memory_order_relaxed);
            beast::error_code close_ec;
            socket.close(close_ec);
        } else {
            std::make_shared<Session>(std::move(socket), shared_)->read_next();
        }
        accept_next();
    });
}

}  // namespace reckon::node
