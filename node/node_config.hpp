#pragma once

#include "common/config/host_port.hpp"
#include "common/config/lora_settings.hpp"
#include "common/fusion/default_estimator.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace reckon::node {

/// Everything `reckon-node run` needs; built from defaults, then a JSON config file, then flags.
struct NodeConfig {
    std::uint16_t node_id = 1;
    HostPort air{"127.0.0.1", 1700};  ///< gateway's virtual-air UDP endpoint
    /// "sim:<experiment>": an emulated MPU-9250 fed by the simulator; "mpu9250": the chip on `i2c`.
    std::string imu = "sim:square-4";
    std::string i2c = "/dev/i2c-1";     ///< the MPU-9250's bus (imu "mpu9250")
    std::string gpiochip = "gpiochip0";  ///< GPIO chip (name, path or number) of every line below
    int imu_int = -1;                    ///< MPU INT line offset for data-ready by interrupt; -1: poll
    /// "emulated": an emulated SX1276 on the virtual air (UDP to `air`); "sx127x": the chip on `spi`.
    std::string radio = "emulated";
    std::string spi = "/dev/spidev0.0";  ///< the SX127x's SPI device (radio "sx127x")
    int radio_reset = 22;                ///< SX127x RESET line offset (GPIO22 on the wiring table)
    int radio_dio0 = 25;                 ///< SX127x DIO0 line offset (GPIO25)
    LoraSettings lora;                   ///< channel, SF, bandwidth, power: the gateway's must match
    HostPort http{"127.0.0.1", 8081};  ///< recording-trigger HTTP server
    std::string token;                 ///< Bearer token for the recording endpoints (empty: disabled)
    double rate_hz = 20.0;             ///< IMU sample rate
    double fix_rate_hz = 1.0;          ///< position fixes sent per second
    std::filesystem::path log_dir = ".";  ///< where recordings are written
    std::uint64_t seed = 1;            ///< simulated IMU noise seed
    /// Emulated IMU only: "START_S,END_S[,FIELD_uT]", a magnet beside the sensor for that window
    /// (SimMagDisturbance); empty: none.
    std::string sim_mag_disturbance;
    /// Orientation estimator (registry name); empty: the vehicle's default,
    /// default_estimator_for(vehicle, use_mag) (effective_algorithm).
    std::string algorithm;
    std::string nav = "strapdown";             ///< navigation pipeline: strapdown or thesis
    std::string vehicle = "board";             ///< board, foot or free (strapdown constraints)
    std::string mounting = "0,0,0";            ///< sensor-to-vehicle ROLL,PITCH,YAW [deg]
    std::filesystem::path calibration;         ///< calibration JSON applied to every sample (empty: none)
    bool use_mag = true;                       ///< false: the estimator's IMU-only variant
    /// Whether node_id was given (flag or config key): then it must match the key file's.
    bool node_id_given = false;
    std::filesystem::path key;          ///< the node's key file (reckon-gateway keygen); run needs one
    std::filesystem::path state_dir;    ///< counters and fix journal; empty: log_dir
    std::string region = "eu868";       ///< duty-cycle rules: eu868, us915 or none
    double status_interval_s = 30.0;    ///< a status frame this often (and a probe while the link is down)
    std::uint64_t queue_limit = 100000; ///< fixes the node holds at most for store-and-forward
    std::uint64_t max_connections = 256; ///< HTTP connections open at once; more are closed at accept

    std::filesystem::path effective_state_dir() const { return state_dir.empty() ? log_dir : state_dir; }
};

/// A config file is a short JSON object; anything larger is refused unread.
inline constexpr std::size_t kMaxNodeConfigFileBytes = std::size_t{1} << 20;

/// Reads a JSON config file (keys: node_id, air, imu, i2c, gpiochip, imu_int, radio, spi,
/// radio_reset, radio_dio0, the LoRa keys of LoraSettings, http, token, rate_hz, fix_rate_hz,
/// log_dir, seed, sim_mag_disturbance, algorithm, nav, vehicle, mounting, calibration, use_mag, key, state_dir, region,
/// status_interval_s, queue_limit, max_connections) over `base`. Throws ConfigError naming the file and key
/// (parse_node_config), or the file when it cannot be read or holds more than
/// kMaxNodeConfigFileBytes.
NodeConfig load_node_config(const std::filesystem::path& file, NodeConfig base);

/// The parse of load_node_config, from the file's text; `where` names the source in messages
/// ("config file node.json"). Whatever the text, it returns or throws ConfigError, nothing else.
NodeConfig parse_node_config(std::string_view text, const std::string& where, NodeConfig base);

/// Checks ranges and combinations; throws ConfigError naming the flag and its config key.
void validate(const NodeConfig& c);
/// The estimator the node runs: `algorithm`, or the vehicle's default when it is empty.
std::string effective_algorithm(const NodeConfig& c);

}  // namespace reckon::node
