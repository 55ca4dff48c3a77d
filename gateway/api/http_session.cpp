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
    res.body() = nlohmann::json{{"error", std::string(text)}}.dump();
    res.prepare_payload();
    return res;
}

}  // namespace

HttpSession::HttpSession(boost::asio::ip::tcp::socket socket, const HttpContext& ctx)
    : stream_(std::move(socket)), ctx_(ctx) {}

void HttpSession::run() { read_next(); }

void HttpSession::read_next() {
    parser_.emplace();
    parser_->body_limit(64 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
        self->on_read(ec);
    });
}

void HttpSession::on_read(beast::error_code ec) {
    if (ec == http::error::body_limit) {
        HttpRequest req;
        return send(plain_error(req, http::status::payload_too_large, "request body over 64 KiB"));
    }
    if (ec) return close();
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

void HttpSession::close() {
    beast::error_code ec;
    stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ec);
}

}  // namespace reckon::gateway
