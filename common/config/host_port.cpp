#include "common/config/host_port.hpp"

#include "common/config/config_error.hpp"

#include <charconv>

namespace reckon {

std::optional<HostPort> parse_host_port(std::string_view text) {
    const auto colon = text.rfind(':');
    if (colon == std::string_view::npos) return std::nullopt;
    std::string_view host = text.substr(0, colon);
    const std::string_view port = text.substr(colon + 1);
    if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
    else if (host.find(':') != std::string_view::npos) return std::nullopt;  // bare IPv6 needs brackets
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (port.empty() || ec != std::errc{} || end != port.data() + port.size() || value > 65535) return std::nullopt;
    HostPort hp;
    hp.host = host.empty() ? "0.0.0.0" : std::string(host);
    hp.port = static_cast<std::uint16_t>(value);
    return hp;
}

std::string to_string(const HostPort& hp) {
    const bool v6 = hp.host.find(':') != std::string::npos;
    return (v6 ? "[" + hp.host + "]" : hp.host) + ":" + std::to_string(hp.port);
}

HostPort host_port_flag(std::string_view text, std::string_view flag) {
    const auto hp = parse_host_port(text);
    if (!hp) throw ConfigError(std::string(flag) + ": '" + std::string(text) + "' is not HOST:PORT");
    return *hp;
}

}  // namespace reckon
