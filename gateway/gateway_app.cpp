#include "gateway/gateway_app.hpp"

#include "gateway/api/json_views.hpp"

#include <boost/asio/post.hpp>

#include <iostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace reckon::gateway {

namespace asio = boost::asio;

namespace {

std::int64_t now_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

// Frames ingested per task on the database thread before it looks at its other work again: a
// flood on the air delays a REST request by at most one batch, not by the whole backlog.
constexpr int kIngestBatch = 32;

}  // namespace

GatewayApp::GatewayApp(asio::io_context& net, const GatewayConfig& config, wire::v1::KeyTable keys, AirLimits limits)
    : net_(net),
      config_(config),
      limits_(limits),
      db_work_(asio::make_work_guard(db_io_)),
      store_(config.db),
      commands_(store_),
      rx_queue_(limits.rx_queue_limit),
      hub_(HubLimits{static_cast<std::size_t>(config.max_ws_clients), std::chrono::seconds(config.ws_idle_timeout_s)}),
      ingest_(store_, commands_, stats_, status_, std::move(keys), limits.first_contact),
      router_(store_, commands_, stats_, status_,
              [this] {
                  const double up = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
                  const ConnectionStats& connections = *http_ctx_.connections;
                  const WebSocketCounters& ws = hub_.counters();
                  nlohmann::json queues = nlohmann::json::array();
                  for (const ClientQueueState& q : hub_.client_queues()) {
                      queues.push_back({{"id", q.id}, {"queued", q.queued}, {"dropped", q.dropped}});
                  }
                  nlohmann::json j{{"ws_clients", hub_.size()},
                                   {"uptime_s", up},
                                   {"connections_open", connections.open.load() + hub_.size()},
                                   {"connections_refused", connections.refused.load()},
                                   {"accept_errors", connections.accept_errors.load()},
                                   {"ws_max_clients", hub_.limits().max_clients},
                                   {"ws_refused", ws.refused.load(std::memory_order_relaxed)},
                                   {"ws_oversize_closed", ws.oversize_closed.load(std::memory_order_relaxed)},
                                   {"ws_unresponsive_closed", ws.unresponsive_closed.load(std::memory_order_relaxed)},
                                   {"ws_dropped", ws.dropped.load(std::memory_order_relaxed)},
                                   {"ws_client_queues", std::move(queues)}};
                  j.update(air_stats());
                  return j;
              }),
      http_ctx_{hub_,
                [this](HttpRequest req, std::function<void(HttpResponse)> done) {
                    asio::post(db_io_, [this, req = std::move(req), done = std::move(done)] {
                        done(answer_api(req));
                    });
                },
                config.web, static_cast<std::size_t>(config.ws_queue_limit), static_cast<std::size_t>(config.max_connections)} {}

HttpResponse GatewayApp::answer_api(const HttpRequest& req) {
    // Runs on the database thread: no request may end it, whatever the router did not foresee.
    try {
        return router_.handle(req, now_ms());
    } catch (const std::exception& e) {
        return api_error(req, boost::beast::http::status::internal_server_error, std::string("internal error: ") + e.what());
    } catch (...) {
        return api_error(req, boost::beast::http::status::internal_server_error, "internal error");
    }
}

GatewayApp::~GatewayApp() { stop(); }

void GatewayApp::start() {
    started_ = std::chrono::steady_clock::now();
    try {
        listener_.emplace(net_, config_.http, http_ctx_);
    } catch (const std::exception& e) {
        throw std::runtime_error("--http " + to_string(config_.http) + ": " + e.what());
    }
    hw::LoraRadioSetup setup;
    if (config_.radio == "sx127x") {
        setup = hw::sx127x_radio_setup(config_.lora, config_.spi, config_.gpiochip, config_.radio_reset, config_.radio_dio0);
    } else {
        setup.lora = config_.lora;
        setup.air_address = config_.air.host == "localhost" ? "127.0.0.1" : config_.air.host;
        setup.air_port = config_.air.port;
        setup.air_limits = limits_.peers;
        setup.link = limits_.emulated_link;
    }
    try {
        radio_ = std::make_unique<hw::LoraRadio>(setup);
    } catch (const std::exception& e) {
        throw std::runtime_error(std::string(config_.radio == "sx127x" ? "--radio sx127x: " : "--air " + to_string(config_.air) + ": ") +
                                 e.what());
    }
    // Packets arrive on the radio's thread; everything else happens on ours and the db thread.
    link_ = std::make_unique<hw::LoraLink>(radio_->transceiver(), hw::LoraLink::Mode::always_listening,
                                           std::chrono::milliseconds(0), 64,
                                           [this](hw::LoraPacket p) { on_air_frame(std::move(p)); });
    db_thread_ = std::thread([this] { db_io_.run(); });
    link_->start();
}

void GatewayApp::stop() {
    if (listener_) listener_->stop();
    if (link_) link_->stop();
    db_work_.reset();
    if (db_thread_.joinable()) db_thread_.join();
}

std::string GatewayApp::air_description() const {
    if (radio_ && radio_->air()) return config_.air.host + ":" + std::to_string(radio_->air()->port());
    return "sx127x:" + config_.spi;
}

nlohmann::json GatewayApp::air_stats() const {
    nlohmann::json j{{"crc_errors", stats_.crc_errors.load(std::memory_order_relaxed)},
                     {"rx_queue_dropped", rx_queue_.dropped()},
                     {"rx_queue_depth", rx_queue_.size()},
                     {"first_contact_throttled", stats_.first_contact_throttled.load(std::memory_order_relaxed)}};
    if (radio_ && radio_->air()) {
        const hw::VirtualAir& air = *radio_->air();
        j["air_peers"] = air.peer_count();
        j["air_peers_evicted"] = air.peers_evicted();
        j["air_peers_expired"] = air.peers_expired();
        j["air_non_frame_datagrams"] = air.malformed();
        j["air_airtime_clamped"] = air.airtime_clamped();
    }
    if (radio_ && radio_->emulator()) {
        j["radio_carriers_dropped"] = radio_->emulator()->carriers_dropped();
        j["radio_rx_backlog_dropped"] = radio_->emulator()->rx_backlog_dropped();
    }
    return j;
}

void GatewayApp::on_air_frame(hw::LoraPacket packet) {
    if (packet.crc_error) {
        // A corrupted packet is no frame of anyone's (noise, a collision): counted, not ingested.
        stats_.crc_errors.fetch_add(1, std::memory_order_relaxed);
        return;
    }
    if (rx_queue_.push({std::move(packet.bytes), RadioMeta{packet.rssi_dbm, packet.snr_db}}))
        asio::post(db_io_, [this] { drain_rx_queue(); });
}

void GatewayApp::drain_rx_queue() {
    for (int i = 0; i < kIngestBatch; ++i) {
        auto item = rx_queue_.pop();
        if (!item) return;  // idle again: the next frame heard posts a new drain
        ingest_one(std::move(*item));
    }
    asio::post(db_io_, [this] { drain_rx_queue(); });
}

void GatewayApp::ingest_one(ReceiveQueue::Item item) {
    const std::vector<std::uint8_t>& frame = item.frame;
    const RadioMeta& meta = item.meta;
    IngestResult r;
    try {
        r = ingest_.on_frame(frame, now_ms(), meta);
    } catch (const StoreError& e) {
        // The frame is lost, as on a busy radio; the database and earlier fixes are intact,
        // and the node's counter was not advanced, so its re-sent fixes are accepted.
        std::cerr << "reckon-gateway: could not store a frame: " << e.what() << "\n";
        return;
    } catch (const std::exception& e) {
        // Not expected (the payload was verified and decoded); one frame must not end the
        // database thread.
        std::cerr << "reckon-gateway: could not handle a " << frame.size() << "-byte frame: " << e.what() << "\n";
        return;
    }
    if (r.reason) {
        // Log the first rejects in full and then one in a thousand: a noisy neighbour on our
        // frequency must not fill the disk.
        const std::uint64_t total = stats_.frames_rejected.load();
        if (rejects_logged_ < 10 || total % 1000 == 0) {
            std::cerr << "reckon-gateway: rejected a " << frame.size() << "-byte frame";
            if (r.node_id != 0) std::cerr << " of node " << r.node_id;
            std::cerr << " (RSSI " << meta.rssi_dbm << " dBm, SNR " << meta.snr_db << " dB): " << r.rejected
                      << (r.duplicate_frame ? ", a duplicate of a frame already accepted" : "") << " ("
                      << stats_.rejected(*r.reason) << " " << wire::v1::reason_name(*r.reason) << ", " << total
                      << " rejected so far)\n";
        }
        ++rejects_logged_;
        return;
    }
    if (!r.downlink_error.empty()) {
        std::cerr << "reckon-gateway: no answer to node " << r.node_id << ": " << r.downlink_error << "\n";
    }
    // The answer goes out at once: the node listens only in a short window after its uplink.
    if (r.downlink && link_) {
        link_->send(std::move(*r.downlink));
        stats_.downlinks_sent.fetch_add(1, std::memory_order_relaxed);
    }
    if (r.stored.empty()) return;
    std::vector<std::string> messages;
    messages.reserve(r.stored.size());
    for (const StoredFix& f : r.stored) {
        nlohmann::json j = to_json(f);
        j["type"] = "fix";
        messages.push_back(j.dump());
    }
    asio::post(net_, [this, messages = std::move(messages)] {
        for (const std::string& m : messages) hub_.broadcast(m);
    });
}

}  // namespace reckon::gateway
