#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace reckon {

/// A network address as given on a command line: "HOST:PORT", "[v6]:PORT" or ":PORT".
struct HostPort {
    std::string host;  ///< name or address; "0.0.0.0" when the text left it out
    std::uint16_t port = 0;  ///< 0 asks the system for a free port when binding
};

/// Parses "HOST:PORT"; std::nullopt when the port is missing, not a number or above 65535.
std::optional<HostPort> parse_host_port(std::string_view text);

std::string to_string(const HostPort& hp);

/// parse_host_port for a command-line flag: throws ConfigError "<flag>: '<text>' is not HOST:PORT".
HostPort host_port_flag(std::string_view text, std::string_view flag);

}  // namespace reckon
