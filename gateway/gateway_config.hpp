#pragma once

#include "common/config/host_port.hpp"
#include "common/config/lora_settings.hpp"

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace reckon::gateway {

/// The largest --max-connections (max_connections) accepted.
inline constexpr int kMaxConnectionsLimit = 1000000;

/// Everything `reckon-gateway serve` needs; defaults, then a JSON config file, then flags.
struct GatewayConfig {
    HostPort http{"127.0.0.1", 8080};  ///< dashboard and REST API
    HostPort air{"127.0.0.1", 1700};   ///< virtual-air UDP endpoint of the emulated radio (IPv4)
    /// "emulated": an emulated SX1276 on the virtual air at `air`; "sx127x": the chip on `spi`
    /// (a Pi with a LoRa HAT). The same SX127x driver runs either.
    std::string radio = "emulated";
    std::string spi = "/dev/spidev0.0";
    std::string gpiochip = "gpiochip0";
    int radio_reset = 22;  ///< RESET line offset
    int radio_dio0 = 25;   ///< DIO0 line offset
    LoraSettings lora;     ///< must match the nodes' settings
    std::filesystem::path db = "reckon.db";
    std::filesystem::path web = "web";  ///< static dashboard files
    /// Directory of trusted node key files (*.json, keygen's output); empty: none, and every
    /// frame is rejected as unknown_node.
    std::filesystem::path keys;
    /// Per WebSocket client: messages waiting beyond this drop the oldest (a slow tab never
    /// stalls ingest or grows memory).
    int ws_queue_limit = 512;
    /// HTTP connections (WebSocket clients included) open at once; more are closed at accept.
    int max_connections = 256;
    /// WebSocket clients connected (or in their handshake) at once; an upgrade past it is
    /// refused with 503 (counted in /api/stats ws_refused).
    int max_ws_clients = 64;
    /// A WebSocket client that sends nothing is pinged after half of this, and closed if it has
    /// not answered by the end (it stopped reading; ws_unresponsive_closed).
    int ws_idle_timeout_s = 60;
};

/// A config file is a short JSON object; anything larger is refused unread.
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;

/// Reads a JSON config file (keys: http, air, radio, spi, gpiochip, radio_reset, radio_dio0, the
/// LoRa keys of LoraSettings, db, web, keys, ws_queue_limit, max_connections, max_ws_clients,
/// ws_idle_timeout_s) over `base`; throws ConfigError naming the file and key
/// (parse_gateway_config), or the file when it cannot be read or holds more than kMaxConfigFileBytes.
GatewayConfig load_gateway_config(const std::filesystem::path& file, GatewayConfig base);

/// The parse of load_gateway_config, from the file's text; `where` names the source in messages
/// ("config file gw.json"). Whatever the text, it returns or throws ConfigError, nothing else.
GatewayConfig parse_gateway_config(std::string_view text, const std::string& where, GatewayConfig base);

/// Checks the combination; throws ConfigError naming the flag and config key.
void validate(const GatewayConfig& c);

}  // namespace reckon::gateway
