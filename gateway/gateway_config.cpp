#include "gateway/gateway_config.hpp"

#include "common/config/json_fields.hpp"

#include <fstream>

namespace reckon::gateway {

GatewayConfig load_gateway_config(const std::filesystem::path& file, GatewayConfig c) {
    const std::string where = "config file " + file.string();
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ConfigError(where + ": cannot be read");
    // At most one byte more than allowed: a device such as /dev/zero, or a runaway file, is
    // refused without reading it all.
    std::string text(kMaxConfigFileBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    if (in.bad()) throw ConfigError(where + ": cannot be read");
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxConfigFileBytes) {
        throw ConfigError(where + ": larger than " + std::to_string(kMaxConfigFileBytes) + " bytes, not a config file");
    }
    return parse_gateway_config(text, where, std::move(c));
}

GatewayConfig parse_gateway_config(std::string_view text, const std::string& where, GatewayConfig c) {
    const nlohmann::json j = parse_json_config(text, where);
    const JsonFields f(j, where);
    f.allow_only({"http", "air", "radio", "spi", "gpiochip", "radio_reset", "radio_dio0", "db", "web", "keys", "ws_queue_limit",
                  "max_connections", "max_ws_clients", "ws_idle_timeout_s"},
                 kLoraKeys);
    auto host_port = [&](const char* key) {
        const std::string text_value = f.string(key);
        const auto hp = parse_host_port(text_value);
        if (!hp) throw ConfigError(where + ": key '" + key + "': '" + message_excerpt(text_value) + "' is not HOST:PORT");
        return *hp;
    };
    if (f.has("http")) c.http = host_port("http");
    if (f.has("air")) c.air = host_port("air");
    if (f.has("radio")) c.radio = f.string("radio");
    if (f.has("spi")) c.spi = f.string("spi");
    if (f.has("gpiochip")) c.gpiochip = f.string("gpiochip");
    if (f.has("radio_reset")) c.radio_reset = f.int_integer("radio_reset");
    if (f.has("radio_dio0")) c.radio_dio0 = f.int_integer("radio_dio0");
    read_lora_settings(f, c.lora);
    if (f.has("db")) c.db = f.string("db");
    if (f.has("web")) c.web = f.string("web");
    if (f.has("keys")) c.keys = f.string("keys");
    if (f.has("ws_queue_limit")) {
        const long long n = f.integer("ws_queue_limit");
        if (n < 1 || n > 100000) throw ConfigError(where + ": key 'ws_queue_limit' must be 1..100000");
        c.ws_queue_limit = static_cast<int>(n);
    }
    if (f.has("max_connections")) {
        const long long n = f.integer("max_connections");
        if (n < 1 || n > kMaxConnectionsLimit) {
            throw ConfigError(where + ": key 'max_connections' must be 1.." + std::to_string(kMaxConnectionsLimit));
        }
        c.max_connections = static_cast<int>(n);
    }
    if (f.has("max_ws_clients")) {
        const long long n = f.integer("max_ws_clients");
        if (n < 1 || n > 100000) throw ConfigError(where + ": key 'max_ws_clients' must be 1..100000");
        c.max_ws_clients = static_cast<int>(n);
    }
    if (f.has("ws_idle_timeout_s")) {
        const long long n = f.integer("ws_idle_timeout_s");
        if (n < 2 || n > 86400) throw ConfigError(where + ": key 'ws_idle_timeout_s' must be 2..86400");
        c.ws_idle_timeout_s = static_cast<int>(n);
    }
    return c;
}

void validate(const GatewayConfig& c) {
    if (c.radio != "emulated" && c.radio != "sx127x") {
        throw ConfigError("--radio (radio) must be emulated or sx127x, got '" + c.radio + "'");
    }
    if (c.radio_reset < 0 || c.radio_dio0 < 0) throw ConfigError("--reset/--dio0 (radio_reset/radio_dio0) must be line offsets");
    validate(c.lora);
    if (c.db.empty()) throw ConfigError("--db (db) must name a file");
    std::error_code ec;
    if (!std::filesystem::is_directory(c.web, ec)) {
        throw ConfigError("--web (web): '" + c.web.string() + "' is not a directory");
    }
    if (!std::filesystem::exists(c.web / "index.html", ec)) {
        throw ConfigError("--web (web): '" + c.web.string() + "' has no index.html");
    }
    if (!c.keys.empty() && !std::filesystem::is_directory(c.keys, ec)) {
        throw ConfigError("--keys (keys): '" + c.keys.string() + "' is not a directory");
    }
}

}  // namespace reckon::gateway
