#include "node/node_config.hpp"

#include "common/config/json_fields.hpp"
#include "common/config/mounting.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/nav/pipelines.hpp"
#include "common/sim/experiments.hpp"
#include "common/hw/lora_radio.hpp"
#include "common/hw/sx127x_transceiver.hpp"
#include "common/wire/duty_cycle.hpp"
#include "common/wire/lora_airtime.hpp"
#include "node/mpu9250_source.hpp"

#include <cmath>

#include <fstream>

namespace reckon::node {
namespace {

HostPort host_port(const std::string& text, const std::string& what) {
    const auto hp = parse_host_port(text);
    if (!hp) throw ConfigError(what + ": '" + message_excerpt(text) + "' is not HOST:PORT");
    return *hp;
}

}  // namespace

NodeConfig load_node_config(const std::filesystem::path& file, NodeConfig c) {
    const std::string where = "config file " + file.string();
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ConfigError(where + ": cannot be read");
    // At most one byte more than allowed: a device such as /dev/zero, or a runaway file, is
    // refused without reading it all.
    std::string text(kMaxNodeConfigFileBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    if (in.bad()) throw ConfigError(where + ": cannot be read");
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxNodeConfigFileBytes) {
        throw ConfigError(where + ": larger than " + std::to_string(kMaxNodeConfigFileBytes) + " bytes, not a config file");
    }
    return parse_node_config(text, where, std::move(c));
}

NodeConfig parse_node_config(std::string_view text, const std::string& where, NodeConfig c) {
    const nlohmann::json j = parse_json_config(text, where);
    const JsonFields f(j, where);
    f.allow_only({"node_id", "air", "imu", "i2c", "gpiochip", "imu_int", "radio", "spi", "radio_reset", "radio_dio0",
                  "http", "token", "rate_hz", "fix_rate_hz", "log_dir", "seed", "sim_mag_disturbance", "algorithm", "nav", "vehicle",
                  "mounting", "calibration", "use_mag", "key", "state_dir", "region", "status_interval_s", "queue_limit",
                  "max_connections"},
                 kLoraKeys);
    if (f.has("node_id")) {
        const long long id = f.integer("node_id");
        if (id < 1 || id > 65535) throw ConfigError(where + ": key 'node_id' must be 1..65535");
        c.node_id = static_cast<std::uint16_t>(id);
        c.node_id_given = true;
    }
    if (f.has("air")) c.air = host_port(f.string("air"), where + ": key 'air'");
    if (f.has("http")) c.http = host_port(f.string("http"), where + ": key 'http'");
    if (f.has("imu")) c.imu = f.string("imu");
    if (f.has("i2c")) c.i2c = f.string("i2c");
    if (f.has("gpiochip")) c.gpiochip = f.string("gpiochip");
    if (f.has("imu_int")) c.imu_int = f.int_integer("imu_int");
    if (f.has("radio")) c.radio = f.string("radio");
    if (f.has("spi")) c.spi = f.string("spi");
    if (f.has("radio_reset")) c.radio_reset = f.int_integer("radio_reset");
    if (f.has("radio_dio0")) c.radio_dio0 = f.int_integer("radio_dio0");
    read_lora_settings(f, c.lora);
    if (f.has("token")) c.token = f.string("token");
    if (f.has("rate_hz")) c.rate_hz = f.number("rate_hz");
    if (f.has("fix_rate_hz")) c.fix_rate_hz = f.number("fix_rate_hz");
    if (f.has("log_dir")) c.log_dir = f.string("log_dir");
    if (f.has("algorithm")) c.algorithm = f.string("algorithm");
    if (f.has("nav")) c.nav = f.string("nav");
    if (f.has("vehicle")) c.vehicle = f.string("vehicle");
    if (f.has("mounting")) c.mounting = f.string("mounting");
    if (f.has("calibration")) c.calibration = f.string("calibration");
    if (f.has("use_mag")) c.use_mag = f.boolean("use_mag");
    if (f.has("key")) c.key = f.string("key");
    if (f.has("state_dir")) c.state_dir = f.string("state_dir");
    if (f.has("region")) c.region = f.string("region");
    if (f.has("status_interval_s")) c.status_interval_s = f.number("status_interval_s");
    if (f.has("queue_limit")) {
        const long long n = f.integer("queue_limit");
        if (n < 1) throw ConfigError(where + ": key 'queue_limit' must be at least 1 fix");
        c.queue_limit = static_cast<std::uint64_t>(n);
    }
    if (f.has("max_connections")) {
        const long long n = f.integer("max_connections");
        if (n < 1) throw ConfigError(where + ": key 'max_connections' must be at least 1");
        c.max_connections = static_cast<std::uint64_t>(n);
    }
    if (f.has("sim_mag_disturbance")) c.sim_mag_disturbance = f.string("sim_mag_disturbance");
    if (f.has("seed")) {
        const long long s = f.integer("seed");
        if (s < 0) throw ConfigError(where + ": key 'seed' must be >= 0");
        c.seed = static_cast<std::uint64_t>(s);
    }
    return c;
}

std::string effective_algorithm(const NodeConfig& c) {
    if (!c.algorithm.empty()) return c.algorithm;
    const auto vehicle = parse_vehicle(c.vehicle);
    return std::string(default_estimator_for(vehicle.value_or(Vehicle::board), c.use_mag));
}

void validate(const NodeConfig& c) {
    if (c.node_id == 0) throw ConfigError("--node-id (node_id) must be 1..65535");
    if (!(c.rate_hz >= 20.0 && c.rate_hz <= 1000.0)) {
        throw ConfigError("--rate (rate_hz) must be 20..1000 Hz, got " + std::to_string(c.rate_hz));
    }
    if (!(c.fix_rate_hz > 0.0 && c.fix_rate_hz <= c.rate_hz && c.fix_rate_hz <= 50.0)) {
        throw ConfigError("--fix-rate (fix_rate_hz) must be above 0 and at most 50 Hz and the sample rate, got " +
                          std::to_string(c.fix_rate_hz));
    }
    constexpr std::string_view sim_prefix = "sim:";
    if (c.imu != "mpu9250") {
        if (c.imu.rfind(sim_prefix, 0) != 0) {
            throw ConfigError("--imu (imu) must be sim:<experiment> (an emulated MPU-9250) or mpu9250 (the chip on --i2c), got '" +
                              c.imu + "'");
        }
        const std::string_view name = std::string_view(c.imu).substr(sim_prefix.size());
        if (!sim::experiment_path(name) && !sim::make_experiment(name)) {
            std::string known;
            for (const auto& n : sim::all_experiment_names()) known += (known.empty() ? "" : ", ") + n;
            throw ConfigError("--imu (imu): unknown experiment '" + std::string(name) + "' (known: " + known + ")");
        }
    }
    if (!c.sim_mag_disturbance.empty()) {
        if (c.imu.rfind(sim_prefix, 0) != 0) {
            throw ConfigError("--sim-mag-disturbance (sim_mag_disturbance) needs an emulated IMU (--imu sim:<experiment>)");
        }
        if (!parse_sim_mag_disturbance(c.sim_mag_disturbance)) {
            throw ConfigError("--sim-mag-disturbance (sim_mag_disturbance) must be START_S,END_S[,FIELD_uT] with 0 <= START_S < END_S "
                              "and |FIELD_uT| <= 4900, got '" + c.sim_mag_disturbance + "'");
        }
    }
    if (!mpu9250_rate_supported(c.rate_hz)) {
        throw ConfigError("--rate (rate_hz) must be 1000/N Hz, the MPU-9250's divider (20, 25, 40, 50, 100, 125, 200, 250, "
                          "500, 1000, ...), got " + std::to_string(c.rate_hz));
    }
    if (c.imu_int < -1) throw ConfigError("--imu-int (imu_int) must be a line offset, or -1 to poll");
    if (c.radio != "emulated" && c.radio != "sx127x") {
        throw ConfigError("--radio (radio) must be emulated or sx127x, got '" + c.radio + "'");
    }
    if (c.radio_reset < 0 || c.radio_dio0 < 0) throw ConfigError("--reset/--dio0 (radio_reset/radio_dio0) must be line offsets");
    validate(c.lora);
    if (!parse_vehicle(c.vehicle)) throw ConfigError("--vehicle (vehicle) must be board, foot or free, got '" + c.vehicle + "'");
    const std::string algorithm = effective_algorithm(c);
    if (!find_estimator(algorithm)) {
        std::string known;
        for (const auto& e : estimator_registry()) known += (known.empty() ? "" : ", ") + std::string(e.name);
        throw ConfigError("--algorithm (algorithm): unknown estimator '" + algorithm + "' (known: " + known + ")");
    }
    if (!c.use_mag && !find_estimator(algorithm)->has_imu_variant()) {
        throw ConfigError("--no-mag (use_mag): " + algorithm + " needs the magnetometer");
    }
    if (c.nav != "strapdown" && c.nav != "thesis") {
        throw ConfigError("--nav (nav) must be strapdown or thesis, got '" + c.nav + "'");
    }
    if (!parse_mounting_deg(c.mounting)) {
        throw ConfigError("--mounting (mounting) must be ROLL,PITCH,YAW in degrees, got '" + c.mounting + "'");
    }
    if (c.air.port == 0) throw ConfigError("--air (air) needs a port other than 0");
    const auto region = parse_radio_region(c.region);
    if (!region) throw ConfigError("--region (region) must be eu868, us915 or none, got '" + c.region + "'");
    if (*region == RadioRegion::us915) {
        // The shortest frame the node sends (a status, a single fix: about 18 bytes) must fit the
        // 400 ms dwell time, or nothing could ever go out.
        const double air_s = time_on_air_s(hw::modulation_of(hw::lora_config_from(c.lora)), 18);
        if (air_s > region_rules(*region).max_dwell_s) {
            throw ConfigError("--region us915 (region): an 18-byte frame takes " + std::to_string(std::lround(air_s * 1000)) +
                              " ms at spreading factor " + std::to_string(c.lora.spreading_factor) +
                              ", above the 400 ms dwell limit; use a lower --sf or a wider --bw");
        }
    }
    if (!(c.status_interval_s >= 1.0 && c.status_interval_s <= 86400.0)) {
        throw ConfigError("--status-interval (status_interval_s) must be 1..86400 seconds, got " + std::to_string(c.status_interval_s));
    }
    if (c.queue_limit < 1 || c.queue_limit > 10000000) {
        throw ConfigError("--queue-limit (queue_limit) must be 1..10000000 fixes, got " + std::to_string(c.queue_limit));
    }
    if (c.max_connections < 1 || c.max_connections > 1000000) {
        throw ConfigError("--max-connections (max_connections) must be 1..1000000, got " + std::to_string(c.max_connections));
    }
}

}  // namespace reckon::node
