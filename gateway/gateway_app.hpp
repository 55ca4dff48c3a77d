#pragma once

#include "gateway/api/hub.hpp"
#include "gateway/api/http_session.hpp"
#include "gateway/api/listener.hpp"
#include "gateway/api/router.hpp"
#include "gateway/command_book.hpp"
#include "gateway/gateway_config.hpp"
#include "gateway/ingest.hpp"
#include "gateway/ingest_stats.hpp"
#include "gateway/node_status.hpp"
#include "gateway/receive_queue.hpp"
#include "common/hw/lora_link.hpp"
#include "common/hw/lora_radio.hpp"
#include "gateway/store/store.hpp"

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include <chrono>
#include <optional>
#include <thread>

namespace reckon::gateway {

/// What the air may make the gateway hold or spend (docs/security-air.md). The defaults are
/// sized from what a LoRa channel can carry; tests shrink them to see them bite.
struct AirLimits {
    /// Frames heard and not yet ingested; beyond it the oldest is dropped (rx_queue_dropped).
    std::size_t rx_queue_limit = 1024;
    /// The emulated radio's peer table (air_peers, air_peers_evicted, air_peers_expired).
    hw::VirtualAirLimits peers;
    /// First-contact counter searches per node (first_contact_throttled).
    wire::v1::FirstContactLimiter::Params first_contact;
    /// How the emulated radio hears the air (tests make it lose or corrupt frames).
    hw::LinkModel emulated_link;
};

/// The running gateway. Two threads: the network io_context (sockets, WebSockets, static files)
/// and a database thread that owns the Store, the CommandBook, ingest and the REST router, so
/// that SQLite never blocks a socket and no lock guards the data.
class GatewayApp {
public:
    /// Opens the database (throws StoreError naming the file). `keys`: the trusted nodes
    /// (load_key_directory); empty, every frame is rejected as unknown_node.
    GatewayApp(boost::asio::io_context& net, const GatewayConfig& config, wire::v1::KeyTable keys,
               AirLimits limits = {});
    ~GatewayApp();

    /// Binds the HTTP socket, opens the radio (real or emulated; throws std::runtime_error naming
    /// the flag) and starts the database thread and the radio's.
    void start();
    /// Stops accepting, drains the database thread and joins it.
    void stop();

    boost::asio::ip::tcp::endpoint http_endpoint() const { return listener_->local_endpoint(); }
    /// Where the emulated radio's virtual air is bound ("sx127x on /dev/spidev0.0" for a real one).
    std::string air_description() const;

private:
    void on_air_frame(hw::LoraPacket packet);
    /// Ingests what waits in rx_queue_, a batch at a time (REST requests run in between).
    void drain_rx_queue();
    void ingest_one(ReceiveQueue::Item item);
    /// The air's and the receive path's counters for /api/stats.
    nlohmann::json air_stats() const;
    HttpResponse answer_api(const HttpRequest& req);

    boost::asio::io_context& net_;
    GatewayConfig config_;
    AirLimits limits_;
    boost::asio::io_context db_io_;
    boost::asio::executor_work_guard<boost::asio::io_context::executor_type> db_work_;
    std::thread db_thread_;
    Store store_;
    CommandBook commands_;
    IngestStats stats_;
    ReceiveQueue rx_queue_;
    NodeStatusBook status_;
    Hub hub_;
    Ingest ingest_;
    ApiRouter router_;
    HttpContext http_ctx_;
    std::optional<Listener> listener_;
    std::unique_ptr<hw::LoraRadio> radio_;
    std::unique_ptr<hw::LoraLink> link_;
    std::chrono::steady_clock::time_point started_;
    std::uint64_t rejects_logged_ = 0;
};

}  // namespace reckon::gateway
