#include "gateway/api/http_session.hpp"

#include "gateway/api/static_files.hpp"
#include "gateway/api/websocket_session.hpp"

#include <boost/asio/post.hpp>
#include <boost/beast/http/file_body.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include <chrono>

namespace reckon::gateway {

namespace beast = boost::beast;
namespace http = beast::http;

namespace {

HttpResponse plain_error(const HttpRequest& req, http::status status, std::string_view text) {
    HttpResponse res{status, req.version()};
    res.set(http::field::content_type, "application/json");
    res.keep_alive(req.keep_alive());
    // The text may quote the request (its path): bytes that are not UTF-8 are replaced, not thrown.
    res.body() = nlohmann::json{{"error", std::string(text)}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    res.prepare_payload();
    return res;
}

// Whether a read error says the client sent something we can answer (a limit, a malformed
// request) rather than that the connection ended or timed out.
bool answerable(const beast::error_code& ec) {
    if (ec.category() != beast::http::make_error_code(http::error::bad_target).category()) return false;
    return ec != http::error::end_of_stream && ec != http::error::partial_message;
}

}  // namespace

HttpSession::HttpSession(boost::asio::ip::tcp::socket socket, const HttpContext& ctx)
    : stream_(std::move(socket)), ctx_(ctx), connections_(ctx.connections) {
    connections_->open.fetch_add(1, std::memory_order_relaxed);
}

HttpSession::~HttpSession() { connections_->open.fetch_sub(1, std::memory_order_relaxed); }

void HttpSession::run() { read_next(); }

void HttpSession::read_next() {
    parser_.emplace();
    parser_->body_limit(kBodyLimitBytes);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
        self->on_read(ec);
    });
}

void HttpSession::on_read(beast::error_code ec) {
    if (ec == http::error::body_limit) return refuse(http::status::payload_too_large, "request body over 64 KiB");
    if (ec == http::error::header_limit) {
        return refuse(http::status::request_header_fields_too_large, "request header over 8 KiB");
    }
    if (ec && answerable(ec)) return refuse(http::status::bad_request, "malformed HTTP request: " + ec.message());
    if (ec) return close();  // timeout, or the client closed
    HttpRequest req = parser_->release();
    const std::string_view target = req.target();

    if (beast::websocket::is_upgrade(req)) {
        if (target.substr(0, target.find('?')) != "/ws") return send(plain_error(req, http::status::not_found, "websocket is at /ws"));
        // Every client costs a socket and a queue: past the limit the upgrade is refused before
        // the handshake (clients still in one hold a place too).
        auto ticket = ctx_.hub.admit();
        if (!ticket) {
            HttpResponse res = plain_error(req, http::status::service_unavailable,
                                           "too many WebSocket clients (at most " +
                                               std::to_string(ctx_.hub.limits().max_clients) + "); try again later");
            res.set(http::field::retry_after, "10");
            res.keep_alive(false);
            return send(std::move(res));
        }
        std::make_shared<WebSocketSession>(stream_.release_socket(), std::move(*ticket), ctx_.ws_queue_limit,
                                           ctx_.hub.limits().idle_timeout)
            ->run(std::move(req));
        return;
    }
    if (target.substr(0, 5) == "/api/") {
        // SQLite must not block the network thread: the router runs on the database thread and
        // the response comes back here through the session's executor.
        ctx_.api(std::move(req), [self = shared_from_this()](HttpResponse res) {
            boost::asio::post(self->stream_.get_executor(), [self, res = std::move(res)]() mutable {
                self->send(std::move(res));
            });
        });
        return;
    }
    send_file(req);
}

void HttpSession::send_file(const HttpRequest& req) {
    if (req.method() != http::verb::get) {
        return send(plain_error(req, http::status::method_not_allowed, "use GET"));
    }
    const auto file = resolve_static_path(ctx_.web_root, req.target());
    if (!file) return send(plain_error(req, http::status::not_found, "no such file"));
    http::file_body::value_type body;
    beast::error_code ec;
    body.open(file->c_str(), beast::file_mode::scan, ec);
    if (ec) return send(plain_error(req, http::status::not_found, "no such file"));
    auto res = std::make_shared<http::response<http::file_body>>(
        std::piecewise_construct, std::make_tuple(std::move(body)), std::make_tuple(http::status::ok, req.version()));
    res->set(http::field::content_type, std::string(mime_type(*file)));
    res->set(http::field::cache_control, "no-cache");
    res->keep_alive(req.keep_alive());
    res->prepare_payload();
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code wec, std::size_t) {
        if (wec || !res->keep_alive()) return self->close();
        self->read_next();
    });
}

void HttpSession::send(HttpResponse res) {
    auto shared = std::make_shared<HttpResponse>(std::move(res));
    http::async_write(stream_, *shared, [self = shared_from_this(), shared](beast::error_code ec, std::size_t) {
        if (ec || !shared->keep_alive()) return self->close();
        self->read_next();
    });
}

void HttpSession::refuse(http::status status, std::string_view text) {
    // The header, when it was read, gives the version to answer in; the rest of the request is
    // still unread, so the connection cannot carry another one.
    HttpResponse res = plain_error(parser_->get(), status, text);
    res.keep_alive(false);
    drain_on_close_ = true;
    send(std::move(res));
}

void HttpSession::close() {
    beast::error_code ec;
    stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ec);
    if (drain_on_close_) {
        drain_on_close_ = false;
        stream_.expires_after(std::chrono::seconds(2));
        drain(1024 * 1024);
    }
}

void HttpSession::drain(std::size_t budget_bytes) {
    stream_.async_read_some(buffer_.prepare(16 * 1024), [self = shared_from_this(), budget_bytes](beast::error_code ec,
                                                                                                  std::size_t n) {
        // Ends at the client's close, at the expiry, or past the budget; the socket closes with us.
        if (ec || n >= budget_bytes) return;
        self->drain(budget_bytes - n);
    });
}

}  // namespace reckon::gateway
