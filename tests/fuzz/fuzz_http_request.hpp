#pragma once
// The request a fuzz input stands for, parsed as both servers parse one: Beast's request parser
// with the server's body limit, the whole input offered at once, end of input as the client's close.
#include <boost/asio/buffer.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>

namespace reckon::fuzz {

/// nullopt where the server would answer 4xx without routing (malformed, over a limit, cut short).
inline std::optional<boost::beast::http::request<boost::beast::http::string_body>> parse_http_request(
    const std::uint8_t* data, std::size_t size, std::size_t body_limit_bytes) {
    boost::beast::http::request_parser<boost::beast::http::string_body> parser;
    parser.body_limit(body_limit_bytes);
    parser.eager(true);
    boost::beast::error_code ec;
    std::size_t used = 0;
    while (used < size && !parser.is_done()) {
        const std::size_t n = parser.put(boost::asio::buffer(data + used, size - used), ec);
        if (ec) break;
        used += n;
        if (n == 0) break;
    }
    if (!ec && !parser.is_done() && used == size) parser.put_eof(ec);  // the client closed
    if (ec || !parser.is_done()) return std::nullopt;
    return parser.release();
}

}  // namespace reckon::fuzz
