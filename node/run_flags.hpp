#pragma once
// The flags of `reckon-node run` (and the device flags probe and calibrate share), each mapped to
// the config key of the same meaning: a library, so the tests parse real command lines.
#include "node/node_config.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

namespace reckon::node {

struct RunFlags {
    std::string config, air, imu, http, token, log_dir, algorithm, nav, vehicle, mounting, calibration;
    std::string i2c, gpiochip, radio, spi;
    std::string key, state_dir, region, sim_mag_disturbance;
    double status_interval_s = 0;
    long long queue_limit = 0;
    long long max_connections = 0;
    int imu_int = -1, reset = 0, dio0 = 0;
    double frequency_hz = 0, bandwidth_hz = 0;
    int sf = 0, cr = 0, tx_power = 0, sync_word = 0;
    bool no_mag = false;
    int node_id = 0;
    double rate_hz = 0, fix_rate_hz = 0;
    std::uint64_t seed = 0;
};

/// --imu, --i2c, --gpiochip, --imu-int, --rate, --seed, --sim-mag-disturbance.
void add_imu_flags(CLI::App* cmd, RunFlags& f);
/// --radio, --spi, --reset, --dio0 and the LoRa settings.
void add_radio_flags(CLI::App* cmd, RunFlags& f);
/// Copies the device flags given on `cmd` into `c`.
void merge_devices(const CLI::App& cmd, const RunFlags& f, NodeConfig& c);
/// Every flag of `run`.
void add_run_flags(CLI::App* run, RunFlags& f);
/// Defaults, then --config's keys, then the flags given; validated. Throws ConfigError naming
/// the flag (or the file and key).
NodeConfig merge_run_flags(const CLI::App& run, const RunFlags& f);

}  // namespace reckon::node
