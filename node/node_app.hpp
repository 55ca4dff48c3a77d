#pragma once

#include "common/calib/calibration.hpp"
#include "common/nav/nav_pipeline.hpp"
#include "common/hw/lora_link.hpp"
#include "common/hw/lora_radio.hpp"
#include "common/wire/key_file.hpp"
#include "common/wire/uplink_scheduler.hpp"
#include "common/wire/v1_verifier.hpp"
#include "node/fix_journal.hpp"
#include "node/http_routes.hpp"
#include "node/http_server.hpp"
#include "node/imu_source.hpp"
#include "node/node_config.hpp"
#include "node/node_state.hpp"
#include "node/recorder.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <thread>

namespace reckon::node {

/// The running node. A sensor thread waits for each sample of the IMU driver (data ready by poll
/// or INT line) and posts it to the io_context, where read -> fuse -> navigate runs; every fix
/// period a fix goes to the uplink scheduler (and the fix journal on disk), and a 50 ms timer asks
/// the scheduler for the next frame whenever the radio is idle: wire v1 frames sealed with the
/// node key, inside the region's duty-cycle budget, on the LoRa link, whose own thread keeps the
/// radio (seconds on air at high spreading factors never stall sampling). Downlinks heard in the
/// receive window after each uplink are verified (MIC, counter): receipts confirm fixes, commands
/// are carried out once per seq and acked. All state lives on the io_context thread; the other
/// two threads only post to it.
class NodeApp final : public NodeControl {
public:
    /// Throws std::runtime_error naming the file when the configured calibration is unusable or
    /// the state dir's files are damaged or locked, ConfigError when the key file is missing or
    /// unusable (load_node_key). The node id comes from the key file unless given explicitly.
    NodeApp(boost::asio::io_context& io, const NodeConfig& config, std::unique_ptr<ImuSource> imu);

    ~NodeApp() override;

    /// Opens the radio (real or emulated), binds the HTTP socket and starts sampling; throws
    /// std::runtime_error naming what failed.
    void start();
    void stop();

    boost::asio::ip::tcp::endpoint http_endpoint() const { return http_->local_endpoint(); }
    std::uint16_t node_id() const noexcept { return config_.node_id; }

    nlohmann::json status() const override;
    std::string start_recording() override;
    std::string stop_recording() override;

private:
    void sensor_loop();
    void on_sample(const ImuSample& raw);
    void on_sensor_error(const std::string& what);
    void make_fix();
    void on_tick();
    void schedule_tick();
    bool radio_idle(double now_s);
    double now_s() const;
    wire::v1::StatusReport status_report() const;
    void on_downlink(std::span<const std::uint8_t> frame);
    void on_command(const wire::v1::NodeCommand& cmd);
    /// Carries out a command; an empty string when done, else why it was refused.
    std::string execute(const wire::v1::NodeCommand& cmd);
    std::string set_estimator(std::uint32_t id);
    std::string set_fix_interval(std::uint32_t ticks_10ms);
    void storage_failed(const std::string& what);

    boost::asio::io_context& io_;
    NodeConfig config_;
    std::unique_ptr<ImuSource> imu_;
    Calibration calibration_;
    wire::NodeKey key_;
    std::unique_ptr<NavPipeline> navigator_;
    std::uint32_t estimator_id_ = 0;  ///< navigator_'s estimator as the status frame names it
    Recorder recorder_;
    FixJournal journal_;  ///< before state_: its lock keeps a second process off both files
    NodeStateFile state_;
    wire::v1::UplinkScheduler scheduler_;
    wire::v1::KeyTable downlink_keys_;  ///< this node's key and last accepted downlink counter
    std::unique_ptr<hw::LoraRadio> radio_;
    std::unique_ptr<hw::LoraLink> link_;
    std::optional<HttpServer> http_;
    boost::asio::steady_timer tick_;
    std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
    std::chrono::milliseconds rx_window_{0};
    std::thread sensor_thread_;
    std::atomic<bool> sensor_stop_{false};
    nlohmann::json imu_status_;         ///< the driver's counters, as last posted by the sensor thread
    std::uint64_t sensor_errors_ = 0;
    std::string last_sensor_error_;
    std::uint64_t samples_ = 0;
    // The pipeline's magnetometer verdicts (NavPipeline::mag_verdict), for the status: readings
    // judged, readings rejected, and whether the newest judged one was rejected.
    std::uint64_t mag_judged_samples_ = 0;
    std::uint64_t mag_rejected_samples_ = 0;
    bool mag_disturbed_ = false;
    std::uint64_t samples_per_fix_ = 1;
    std::optional<double> last_t_s_;
    std::uint16_t track_id_ = 1;
    std::uint64_t fixes_made_ = 0;
    std::uint64_t handed_to_radio_ = 0;       ///< frames given to the link this run
    std::optional<double> radio_done_at_s_;   ///< when the link was seen done with all of them
    double last_sync_s_ = 0.0;
    std::uint64_t storage_errors_ = 0;
    std::string last_storage_error_;
    std::uint64_t commands_received_ = 0;
    std::uint64_t downlinks_accepted_ = 0;
    std::map<std::string, std::uint64_t> downlink_rejected_;  ///< by reason_name
    bool stopped_ = false;
};

}  // namespace reckon::node
