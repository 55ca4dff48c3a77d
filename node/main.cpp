// reckon-node: reads the IMU, fuses and dead-reckons on the device, sends fixes on air.
#include "common/config/config_error.hpp"
#include "node/live_calibration.hpp"
#include "node/mpu9250_source.hpp"
#include "node/node_app.hpp"
#include "node/node_config.hpp"
#include "node/probe.hpp"

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>

#include <csignal>
#include <iostream>

namespace {

using reckon::ConfigError;
using reckon::node::NodeConfig;

reckon::HostPort host_port_flag(const std::string& text, const char* flag) {
    const auto hp = reckon::parse_host_port(text);
    if (!hp) throw ConfigError(std::string(flag) + ": '" + text + "' is not HOST:PORT");
    return *hp;
}

struct RunFlags {
    std::string config, air, imu, http, token, log_dir, algorithm, nav, vehicle, mounting, calibration;
    std::string i2c, gpiochip, radio, spi;
    int imu_int = -1, reset = 0, dio0 = 0;
    double frequency_hz = 0, bandwidth_hz = 0;
    int sf = 0, cr = 0, tx_power = 0, sync_word = 0;
    bool no_mag = false;
    int node_id = 0;
    double rate_hz = 0, fix_rate_hz = 0;
    std::uint64_t seed = 0;
};

// The device flags shared by run, calibrate and probe (each maps to the config key of the same
// meaning, see node_config.hpp).
void add_imu_flags(CLI::App* cmd, RunFlags& f) {
    cmd->add_option("--imu", f.imu, "IMU: sim:<experiment> (an emulated MPU-9250 fed by the simulator) or mpu9250 (config: imu)");
    cmd->add_option("--i2c", f.i2c, "the MPU-9250's I2C bus (config: i2c; default /dev/i2c-1)");
    cmd->add_option("--gpiochip", f.gpiochip, "GPIO chip of the INT, RESET and DIO0 lines (config: gpiochip; default gpiochip0)");
    cmd->add_option("--imu-int", f.imu_int, "MPU INT line offset: data ready by interrupt instead of polling (config: imu_int)");
    cmd->add_option("--rate", f.rate_hz, "IMU sample rate in Hz, 1000/N from 20 to 1000 (config: rate_hz; default 20)");
    cmd->add_option("--seed", f.seed, "simulated IMU noise seed (config: seed; default 1)");
}

void add_radio_flags(CLI::App* cmd, RunFlags& f) {
    cmd->add_option("--radio", f.radio, "LoRa radio: emulated (an SX1276 on the virtual air) or sx127x (config: radio)");
    cmd->add_option("--spi", f.spi, "the SX127x's spidev (config: spi; default /dev/spidev0.0)");
    cmd->add_option("--reset", f.reset, "SX127x RESET line offset (config: radio_reset; default 22)");
    cmd->add_option("--dio0", f.dio0, "SX127x DIO0 line offset (config: radio_dio0; default 25)");
    cmd->add_option("--frequency", f.frequency_hz, "LoRa channel in Hz (config: frequency_hz; default 868100000)");
    cmd->add_option("--sf", f.sf, "spreading factor 7..12 (config: spreading_factor; default 7)");
    cmd->add_option("--bw", f.bandwidth_hz, "bandwidth in Hz (config: bandwidth_hz; default 125000)");
    cmd->add_option("--cr", f.cr, "coding rate denominator 5..8 for 4/5..4/8 (config: coding_rate; default 5)");
    cmd->add_option("--tx-power", f.tx_power, "output power on PA_BOOST, 2..20 dBm (config: tx_power_dbm; default 14)");
    cmd->add_option("--sync-word", f.sync_word, "sync word, 0x12 private or 0x34 LoRaWAN (config: sync_word; default 0x12)");
}

void merge_devices(const CLI::App& cmd, const RunFlags& f, NodeConfig& c) {
    if (cmd.count("--imu")) c.imu = f.imu;
    if (cmd.count("--i2c")) c.i2c = f.i2c;
    if (cmd.count("--gpiochip")) c.gpiochip = f.gpiochip;
    if (cmd.count("--imu-int")) c.imu_int = f.imu_int;
    if (cmd.count("--rate")) c.rate_hz = f.rate_hz;
    if (cmd.count("--seed")) c.seed = f.seed;
    if (cmd.get_option_no_throw("--radio") == nullptr) return;
    if (cmd.count("--radio")) c.radio = f.radio;
    if (cmd.count("--spi")) c.spi = f.spi;
    if (cmd.count("--reset")) c.radio_reset = f.reset;
    if (cmd.count("--dio0")) c.radio_dio0 = f.dio0;
    if (cmd.count("--frequency")) c.lora.frequency_hz = f.frequency_hz;
    if (cmd.count("--sf")) c.lora.spreading_factor = f.sf;
    if (cmd.count("--bw")) c.lora.bandwidth_hz = f.bandwidth_hz;
    if (cmd.count("--cr")) c.lora.coding_rate_denominator = f.cr;
    if (cmd.count("--tx-power")) c.lora.tx_power_dbm = f.tx_power;
    if (cmd.count("--sync-word")) c.lora.sync_word = f.sync_word;
}

reckon::node::ImuSetup imu_setup(const NodeConfig& c) {
    reckon::node::ImuSetup s;
    s.imu = c.imu;
    s.i2c = c.i2c;
    s.gpiochip = c.gpiochip;
    s.int_line = c.imu_int;
    s.rate_hz = c.rate_hz;
    s.seed = c.seed;
    s.use_magnetometer = c.use_mag;
    return s;
}

NodeConfig merge(const CLI::App& run, const RunFlags& f) {
    NodeConfig c;
    if (run.count("--config")) c = reckon::node::load_node_config(f.config, c);
    if (run.count("--node-id")) {
        if (f.node_id < 1 || f.node_id > 65535) throw ConfigError("--node-id must be 1..65535");
        c.node_id = static_cast<std::uint16_t>(f.node_id);
    }
    if (run.count("--air")) c.air = host_port_flag(f.air, "--air");
    if (run.count("--http")) c.http = host_port_flag(f.http, "--http");
    merge_devices(run, f, c);
    if (run.count("--token")) c.token = f.token;
    if (run.count("--fix-rate")) c.fix_rate_hz = f.fix_rate_hz;
    if (run.count("--log-dir")) c.log_dir = f.log_dir;
    if (run.count("--algorithm")) c.algorithm = f.algorithm;
    if (run.count("--nav")) c.nav = f.nav;
    if (run.count("--vehicle")) c.vehicle = f.vehicle;
    if (run.count("--mounting")) c.mounting = f.mounting;
    if (run.count("--calibration")) c.calibration = f.calibration;
    if (run.count("--no-mag")) c.use_mag = false;
    reckon::node::validate(c);
    return c;
}

int run_node(const NodeConfig& c) {
    boost::asio::io_context io;
    auto imu = std::make_unique<reckon::node::Mpu9250Source>(imu_setup(c));
    std::cerr << "reckon-node " << c.node_id << ": IMU " << imu->describe() << "\n";
    reckon::node::NodeApp app(io, c, std::move(imu));
    // Handle SIGINT/SIGTERM before announcing readiness, so that a supervisor that stops us as
    // soon as it reads the line below still gets a clean shutdown (the recording closed).
    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code&, int) {
        app.stop();
        io.stop();
    });
    app.start();
    std::cout << "reckon-node " << c.node_id << " listening http=" << app.http_endpoint().address().to_string() << ":"
              << app.http_endpoint().port() << " air=" << reckon::to_string(c.air) << std::endl;
    io.run();
    std::cerr << "reckon-node " << c.node_id << ": stopped\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"reckon-node: IMU dead reckoning on the device, fixes sent over LoRa"};
    app.require_subcommand(1);
    RunFlags f;
    CLI::App* run = app.add_subcommand("run", "sample the IMU, fuse, dead-reckon and send fixes");
    run->add_option("--config", f.config, "JSON config file; flags override its keys")->check(CLI::ExistingFile);
    run->add_option("--air", f.air, "the gateway's virtual-air UDP endpoint HOST:PORT, for the emulated radio (config: air)");
    add_imu_flags(run, f);
    add_radio_flags(run, f);
    run->add_option("--node-id", f.node_id, "node id 1..65535 (config: node_id)");
    run->add_option("--http", f.http, "HTTP trigger API HOST:PORT, port 0 = any free (config: http)");
    run->add_option("--token", f.token, "Bearer token for POST /api/record/* (config: token)");
    run->add_option("--fix-rate", f.fix_rate_hz, "fixes sent per second (config: fix_rate_hz; default 1)");
    run->add_option("--log-dir", f.log_dir, "directory for raw recordings (config: log_dir; default .)");
    run->add_option("--algorithm", f.algorithm,
                    "orientation estimator (config: algorithm; default " + std::string(reckon::kDefaultEstimator) + ")");
    run->add_option("--nav", f.nav, "navigation pipeline: strapdown or thesis (config: nav; default strapdown)");
    run->add_option("--vehicle", f.vehicle, "board, foot or free (config: vehicle; default board)");
    run->add_option("--mounting", f.mounting, "sensor-to-vehicle ROLL,PITCH,YAW in degrees (config: mounting; default 0,0,0)");
    run->add_option("--calibration", f.calibration, "calibration JSON to apply (config: calibration)");
    run->add_flag("--no-mag", f.no_mag, "ignore the magnetometer: IMU-only estimator (config: use_mag false)");

    // probe: what is on the buses.
    RunFlags pf;
    bool probe_emulated = false;
    CLI::App* probe = app.add_subcommand("probe", "find the MPU-9250 and the SX127x and print what they report");
    probe->add_option("--config", pf.config, "JSON config file (its device keys); flags override")->check(CLI::ExistingFile);
    add_imu_flags(probe, pf);
    add_radio_flags(probe, pf);
    probe->add_flag("--emulated", probe_emulated, "probe the emulated MPU-9250 and SX1276 instead of hardware");

    // calibrate: the thesis procedures on the live sensor.
    RunFlags cf;
    bool cal_gyro = false, cal_accel = false, cal_mag = false, no_prompt = false;
    std::string cal_method, cal_output, cal_merge;
    double cal_duration_s = 0.0;
    CLI::App* calibrate = app.add_subcommand("calibrate", "calibrate the gyro, accelerometer or magnetometer, writing the JSON run loads");
    calibrate->add_option("--config", cf.config, "JSON config file (its IMU keys); flags override")->check(CLI::ExistingFile);
    calibrate->add_flag("--gyro", cal_gyro, "gyro bias: keep the sensor still");
    calibrate->add_flag("--accel", cal_accel, "accelerometer: hold it still in six orientations (prompted)");
    calibrate->add_flag("--mag", cal_mag, "magnetometer hard and soft iron: figure-eights through every orientation");
    calibrate->add_option("--method", cal_method, "--accel: six-position (default), ellipsoid, single-position; --mag: ellipsoid (default), minmax");
    calibrate->add_option("--output", cal_output, "calibration JSON to write; its other parts are kept");
    calibrate->add_option("--merge", cal_merge, "take the other parts from this file instead of from --output");
    calibrate->add_option("--duration", cal_duration_s, "seconds to record (accel: per orientation); default 10 / 4 / 30, or the emulated motion's length");
    calibrate->add_flag("--no-prompt", no_prompt, "do not wait for Enter before each step");
    add_imu_flags(calibrate, cf);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        if (run->parsed()) return run_node(merge(*run, f));
        if (probe->parsed()) {
            NodeConfig c;
            if (probe->count("--config")) c = reckon::node::load_node_config(pf.config, c);
            if (!probe_emulated && !probe->count("--config")) {
                c.imu = "mpu9250";
                c.radio = "sx127x";
            }
            if (probe_emulated) {
                c.imu = "sim:square-4";
                c.radio = "emulated";
            }
            merge_devices(*probe, pf, c);
            reckon::node::validate(c);
            reckon::node::ProbeOptions o;
            o.imu = imu_setup(c);
            o.imu.fast = true;  // an emulated IMU answers at once
            if (c.radio == "sx127x") {
                o.radio = reckon::hw::sx127x_radio_setup(c.lora, c.spi, c.gpiochip, c.radio_reset, c.radio_dio0);
            } else {
                o.radio.lora = c.lora;  // an emulated radio on a free port, with nobody in range
            }
            return reckon::node::run_probe(o, std::cout, std::cerr);
        }
        if (calibrate->parsed()) {
            const int chosen = (cal_gyro ? 1 : 0) + (cal_accel ? 1 : 0) + (cal_mag ? 1 : 0);
            if (chosen != 1) throw ConfigError("say what to calibrate: exactly one of --gyro, --accel, --mag");
            NodeConfig c;
            if (calibrate->count("--config")) c = reckon::node::load_node_config(cf.config, c);
            const auto part = cal_gyro ? reckon::CalibrationPart::gyro : cal_accel ? reckon::CalibrationPart::accel : reckon::CalibrationPart::mag;
            // Without a device named, the emulated unit plays the matching simulated motion.
            if (!calibrate->count("--imu") && !calibrate->count("--config")) {
                // The six-position sequence holds still for minutes: a good gyro bias run too.
                c.imu = part == reckon::CalibrationPart::mag ? "sim:calib-mag" : "sim:calib-accel";
            }
            merge_devices(*calibrate, cf, c);
            reckon::node::validate(c);
            reckon::node::LiveCalibrationOptions o;
            o.part = part;
            o.method = cal_method;
            o.imu = imu_setup(c);
            o.duration_s = cal_duration_s;
            o.output = cal_output;
            o.merge = cal_merge;
            o.prompt = !no_prompt;
            return reckon::node::run_live_calibration(o, std::cin, std::cout, std::cerr);
        }
    } catch (const ConfigError& e) {
        std::cerr << "reckon-node: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "reckon-node: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
