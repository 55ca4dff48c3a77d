#include "gateway/commands/serve_command.hpp"

#include "common/config/config_error.hpp"
#include "gateway/gateway_app.hpp"
#include "gateway/gateway_config.hpp"
#include "gateway/key_directory.hpp"
#include "gateway/store/database_file.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>

#include <csignal>
#include <iostream>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace reckon::gateway {
namespace {

/// Removes a database file and its side files; true when the database itself was there.
bool remove_database_file(const std::filesystem::path& db) {
    std::error_code ec;
    const bool removed = std::filesystem::remove(db, ec);
    for (const char* suffix : {"-wal", "-shm", "-journal"}) std::filesystem::remove(db.string() + suffix, ec);
    return removed;
}

}  // namespace

ServeCommand::ServeCommand(CLI::App& app)
    : sub_(app.add_subcommand("serve", "receive fixes from the air, store them, serve the dashboard")) {
    sub_->add_option("--config", config_, "JSON config file; flags override its keys")->check(CLI::ExistingFile);
    sub_->add_option("--http", http_, "dashboard and REST API HOST:PORT, port 0 = any free (config: http)");
    sub_->add_option("--air", air_, "the emulated radio's virtual-air UDP HOST:PORT, port 0 = any free (config: air)");
    sub_->add_option("--radio", radio_, "LoRa radio: emulated (an SX1276 on the virtual air) or sx127x (config: radio)");
    sub_->add_option("--spi", spi_, "the SX127x's spidev (config: spi; default /dev/spidev0.0)");
    sub_->add_option("--gpiochip", gpiochip_, "GPIO chip of RESET and DIO0 (config: gpiochip; default gpiochip0)");
    sub_->add_option("--reset", reset_, "SX127x RESET line offset (config: radio_reset; default 22)");
    sub_->add_option("--dio0", dio0_, "SX127x DIO0 line offset (config: radio_dio0; default 25)");
    sub_->add_option("--frequency", frequency_hz_, "LoRa channel in Hz (config: frequency_hz; default 868100000)");
    sub_->add_option("--sf", sf_, "spreading factor 7..12 (config: spreading_factor; default 7)");
    sub_->add_option("--bw", bandwidth_hz_, "bandwidth in Hz (config: bandwidth_hz; default 125000)");
    sub_->add_option("--cr", cr_, "coding rate denominator 5..8 (config: coding_rate; default 5)");
    sub_->add_option("--tx-power", tx_power_, "downlink power on PA_BOOST, 2..20 dBm (config: tx_power_dbm; default 14)");
    sub_->add_option("--sync-word", sync_word_, "sync word, 0x12 private or 0x34 LoRaWAN (config: sync_word; default 0x12)");
    sub_->add_option("--db", db_, "SQLite database file, created if missing (config: db)");
    sub_->add_option("--web", web_, "directory of the dashboard's static files (config: web)");
    sub_->add_option("--keys", keys_,
                     "directory of trusted node key files, *.json of mode 0600 from keygen (config: keys); "
                     "without it every frame is rejected as unknown_node");
    sub_->add_option("--ws-queue-limit", ws_queue_limit_,
                     "messages a slow WebSocket client may have waiting (config: ws_queue_limit; default 512)");
    sub_->add_option("--max-connections", max_connections_,
                     "HTTP connections (WebSocket clients included) open at once; more are closed at accept "
                     "(config: max_connections; default 256)");
    sub_->add_option("--max-ws-clients", max_ws_clients_,
                     "WebSocket clients at once; more are refused with 503 (config: max_ws_clients; default 64)");
    sub_->add_option("--ws-idle-timeout", ws_idle_timeout_s_,
                     "seconds after which a WebSocket client that answers no ping (it stopped reading) is closed; "
                     "pinged at half of it (config: ws_idle_timeout_s; default 60)");
}

int ServeCommand::run() {
    GatewayConfig c;
    try {
        if (sub_->count("--config")) c = load_gateway_config(config_, c);
        if (sub_->count("--http")) c.http = host_port_flag(http_, "--http");
        if (sub_->count("--air")) c.air = host_port_flag(air_, "--air");
        if (sub_->count("--radio")) c.radio = radio_;
        if (sub_->count("--spi")) c.spi = spi_;
        if (sub_->count("--gpiochip")) c.gpiochip = gpiochip_;
        if (sub_->count("--reset")) c.radio_reset = reset_;
        if (sub_->count("--dio0")) c.radio_dio0 = dio0_;
        if (sub_->count("--frequency")) c.lora.frequency_hz = frequency_hz_;
        if (sub_->count("--sf")) c.lora.spreading_factor = sf_;
        if (sub_->count("--bw")) c.lora.bandwidth_hz = bandwidth_hz_;
        if (sub_->count("--cr")) c.lora.coding_rate_denominator = cr_;
        if (sub_->count("--tx-power")) c.lora.tx_power_dbm = tx_power_;
        if (sub_->count("--sync-word")) c.lora.sync_word = sync_word_;
        if (sub_->count("--db")) c.db = db_;
        if (sub_->count("--web")) c.web = web_;
        if (sub_->count("--keys")) {
            if (keys_.empty()) throw ConfigError("--keys must name a directory");
            c.keys = keys_;
        }
        if (sub_->count("--ws-queue-limit")) {
            if (ws_queue_limit_ < 1 || ws_queue_limit_ > 100000) throw ConfigError("--ws-queue-limit must be 1..100000");
            c.ws_queue_limit = ws_queue_limit_;
        }
        if (sub_->count("--max-connections")) {
            if (max_connections_ < 1 || max_connections_ > kMaxConnectionsLimit) {
                throw ConfigError("--max-connections must be 1.." + std::to_string(kMaxConnectionsLimit));
            }
            c.max_connections = max_connections_;
        }
        if (sub_->count("--max-ws-clients")) {
            if (max_ws_clients_ < 1 || max_ws_clients_ > 100000) throw ConfigError("--max-ws-clients must be 1..100000");
            c.max_ws_clients = max_ws_clients_;
        }
        if (sub_->count("--ws-idle-timeout")) {
            if (ws_idle_timeout_s_ < 2 || ws_idle_timeout_s_ > 86400) throw ConfigError("--ws-idle-timeout must be 2..86400");
            c.ws_idle_timeout_s = ws_idle_timeout_s_;
        }
        validate(c);
    } catch (const ConfigError& e) {
        std::cerr << "reckon-gateway: " << e.what() << "\n";
        return 2;
    }
    wire::v1::KeyTable keys;
    if (c.keys.empty()) {
        std::cerr << "reckon-gateway: warning: no --keys directory (config: keys): every frame will be rejected as "
                     "unknown_node; make node keys with `reckon-gateway keygen --node-id N --output DIR/nodeN.json`\n";
    } else {
        std::vector<IgnoredKeyEntry> ignored;
        try {
            keys = load_key_directory(c.keys, &ignored);
        } catch (const KeyDirectoryError& e) {
            std::cerr << "reckon-gateway: --keys (keys): " << e.what() << "\n";
            return 2;
        }
        for (const IgnoredKeyEntry& e : ignored) {
            std::cerr << "reckon-gateway: warning: --keys (keys): ignoring '" << e.path.string() << "': " << e.why
                      << "; a node whose key is only there is rejected as unknown_node\n";
        }
        if (keys.empty()) {
            std::cerr << "reckon-gateway: warning: --keys (keys) '" << c.keys.string()
                      << "' holds no *.json key file: every frame will be rejected as unknown_node\n";
        } else {
            std::cerr << "reckon-gateway: trusting " << keys.size() << " node key" << (keys.size() == 1 ? "" : "s")
                      << " from '" << c.keys.string() << "' (nodes";
            for (const auto& [id, k] : keys) std::cerr << " " << id;
            std::cerr << ")\n";
        }
    }

    // Whether this run makes the database: if start-up then fails (a port in use, no radio),
    // the file it made is removed again rather than left behind half-used.
    const bool creates_db = inspect_database_file(c.db).kind == DatabaseFileKind::Kind::missing;

    boost::asio::io_context io;
    // Handle SIGINT/SIGTERM before announcing readiness: a supervisor that stops us as soon as it
    // reads the line below must get a clean shutdown, not the default kill.
    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code&, int) { io.stop(); });
    std::optional<GatewayApp> app;
    try {
        app.emplace(io, c, std::move(keys));  // opens (or refuses) the database
        app->start();                         // binds --http, opens the radio
    } catch (const std::exception& e) {
        app.reset();  // closes the database before its file may be removed
        std::cerr << "reckon-gateway: " << e.what() << "\n";
        if (creates_db && remove_database_file(c.db)) {
            std::cerr << "reckon-gateway: removed '" << c.db.string() << "', the database this run had created\n";
        }
        return 1;
    }
    const auto http = app->http_endpoint();
    std::cout << "reckon-gateway listening http=" << http.address().to_string() << ":" << http.port()
              << " air=" << app->air_description() << "\n"
              << "dashboard: http://" << (http.address().is_unspecified() ? "127.0.0.1" : http.address().to_string())
              << ":" << http.port() << "/" << std::endl;
    io.run();
    app->stop();
    std::cerr << "reckon-gateway: stopped\n";
    return 0;
}

}  // namespace reckon::gateway
