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

}  // namespace

GatewayApp::GatewayApp(asio::io_context& net, const GatewayConfig& config, wire::v1::KeyTable keys)
    : net_(net),
      config_(config),
      db_work_(asio::make_work_guard(db_io_)),
      store_(config.db),
      commands_(store_),
      hub_(HubLimits{static_cast<std::size_t>(config.max_ws_clients), std::chrono::seconds(config.ws_idle_timeout_s)}),
      ingest_(store_, commands_, stats_, status_, std::move(keys)),
      router_(store_, commands_, stats_, status_,
              [this] {
                  const double up = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
                  const WebSocketCounters& ws = hub_.counters();
                  nlohmann::json queues = nlohmann::json::array();
                  for (const ClientQueueState& q : hub_.client_queues()) {
                      queues.push_back({{"id", q.id}, {"queued", q.queued}, {"dropped", q.dropped}});
                  }
                  return nlohmann::json{{"ws_clients", hub_.size()},
                                        {"uptime_s", up},
                                        {"ws_max_clients", hub_.limits().max_clients},
                                        {"ws_refused", ws.refused.load(std::memory_order_relaxed)},
                                        {"ws_oversize_closed", ws.oversize_closed.load(std::memory_order_relaxed)},
                                        {"ws_unresponsive_closed", ws.unresponsive_closed.load(std::memory_order_relaxed)},
                                        {"ws_dropped", ws.dropped.load(std::memory_order_relaxed)},
                                        {"ws_client_queues", std::move(queues)}};
              }),
      http_ctx_{hub_,
                [this](HttpRequest req, std::function<void(HttpResponse)> done) {
                    asio::post(db_io_, [this, req = std::move(req), done = std::move(done)] {
                        done(router_.handle(req, now_ms()));
                    });
                },
                config.web, static_cast<std::size_t>(config.ws_queue_limit)} {}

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

void GatewayApp::on_air_frame(hw::LoraPacket packet) {
    if (packet.crc_error) {
        // A corrupted packet is no frame of anyone's; the link has counted it.
        return;
    }
    asio::post(db_io_, [this, frame = std::move(packet.bytes), meta = RadioMeta{packet.rssi_dbm, packet.snr_db}] {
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
    });
}

}  // namespace reckon::gateway
