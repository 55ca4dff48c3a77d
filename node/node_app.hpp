#pragma once

#include "common/calib/calibration.hpp"
#include "common/nav/nav_pipeline.hpp"
#include "common/wire/frames.hpp"
#include "common/hw/lora_link.hpp"
#include "common/hw/lora_radio.hpp"
#include "node/http_routes.hpp"
#include "node/http_server.hpp"
#include "node/imu_source.hpp"
#include "node/node_config.hpp"
#include "node/recorder.hpp"

#include <boost/asio/io_context.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <thread>

namespace reckon::node {

/// The running node. A sensor thread waits for each sample of the IMU driver (data ready by poll
/// or INT line) and posts it to the io_context, where read -> fuse -> navigate runs; every fix
/// period a fix frame is queued on the LoRa link, whose own thread keeps the radio (seconds on
/// air at high spreading factors never stall sampling). Downlink commands (heard in the receive
/// window after each uplink) and the HTTP trigger start and stop recordings. All state lives on
/// the io_context thread; the other two threads only post to it.
class NodeApp final : public NodeControl {
public:
    /// Throws std::runtime_error naming the file when the configured calibration is unusable.
    NodeApp(boost::asio::io_context& io, const NodeConfig& config, std::unique_ptr<ImuSource> imu);

    ~NodeApp() override;

    /// Opens the radio (real or emulated), binds the HTTP socket and starts sampling; throws
    /// std::runtime_error naming what failed.
    void start();
    void stop();

    boost::asio::ip::tcp::endpoint http_endpoint() const { return http_->local_endpoint(); }

    nlohmann::json status() const override;
    std::string start_recording() override;
    std::string stop_recording() override;

private:
    void sensor_loop();
    void on_sample(const ImuSample& raw);
    void on_sensor_error(const std::string& what);
    void send_fix();
    void on_downlink(std::span<const std::uint8_t> frame);

    boost::asio::io_context& io_;
    NodeConfig config_;
    std::unique_ptr<ImuSource> imu_;
    Calibration calibration_;
    std::unique_ptr<NavPipeline> navigator_;
    Recorder recorder_;
    std::unique_ptr<hw::LoraRadio> radio_;
    std::unique_ptr<hw::LoraLink> link_;
    std::optional<HttpServer> http_;
    std::thread sensor_thread_;
    std::atomic<bool> sensor_stop_{false};
    nlohmann::json imu_status_;         ///< the driver's counters, as last posted by the sensor thread
    std::uint64_t sensor_errors_ = 0;
    std::string last_sensor_error_;
    std::uint64_t samples_ = 0;
    std::uint64_t samples_per_fix_ = 1;
    std::optional<double> last_t_s_;
    std::uint16_t track_id_ = 1;
    std::uint32_t fix_seq_ = 0;
    std::uint16_t acked_command_seq_ = 0;
    std::uint64_t commands_received_ = 0;
    std::uint64_t frames_rejected_ = 0;
    bool stopped_ = false;
};

}  // namespace reckon::node
