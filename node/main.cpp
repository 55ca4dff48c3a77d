// reckon-node: reads the IMU, fuses and dead-reckons on the device, sends fixes on air.
#include "common/config/config_error.hpp"
#include "node/live_calibration.hpp"
#include "node/mpu9250_source.hpp"
#include "node/node_app.hpp"
#include "node/node_config.hpp"
#include "node/probe.hpp"
#include "node/run_flags.hpp"

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>

#include <csignal>
#include <iostream>

namespace {

using reckon::ConfigError;
using reckon::node::NodeConfig;
using reckon::node::RunFlags;
using reckon::node::add_imu_flags;
using reckon::node::add_radio_flags;
using reckon::node::merge_devices;

reckon::node::ImuSetup imu_setup(const NodeConfig& c) {
    reckon::node::ImuSetup s;
    s.imu = c.imu;
    s.i2c = c.i2c;
    s.gpiochip = c.gpiochip;
    s.int_line = c.imu_int;
    s.rate_hz = c.rate_hz;
    s.seed = c.seed;
    s.use_magnetometer = c.use_mag;
    if (!c.sim_mag_disturbance.empty()) s.mag_disturbance = reckon::node::parse_sim_mag_disturbance(c.sim_mag_disturbance);
    return s;
}

int run_node(const NodeConfig& c) {
    boost::asio::io_context io;
    auto imu = std::make_unique<reckon::node::Mpu9250Source>(imu_setup(c));
    const std::string imu_name = imu->describe();
    reckon::node::NodeApp app(io, c, std::move(imu));
    std::cerr << "reckon-node " << app.node_id() << ": IMU " << imu_name << "\n";
    // Handle SIGINT/SIGTERM before announcing readiness, so that a supervisor that stops us as
    // soon as it reads the line below still gets a clean shutdown (the recording closed).
    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code&, int) {
        app.stop();
        io.stop();
    });
    app.start();
    std::cout << "reckon-node " << app.node_id() << " listening http=" << app.http_endpoint().address().to_string() << ":"
              << app.http_endpoint().port() << " air=" << reckon::to_string(c.air) << std::endl;
    io.run();
    std::cerr << "reckon-node " << app.node_id() << ": stopped\n";
    return 0;
}

/// As the gateway's: --help exits 0, every other parse error is a usage error, exit 2 (not
/// CLI11's own 106 for a missing subcommand), with the usage when no subcommand was given.
int parse_error_status(CLI::App& app, const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && app.get_subcommands().empty()) {
        std::cerr << e.what() << "\n\n" << app.help();
        return 2;
    }
    app.exit(e);
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"reckon-node: IMU dead reckoning on the device, fixes sent over LoRa"};
    app.require_subcommand(1);
    RunFlags f;
    CLI::App* run = app.add_subcommand("run", "sample the IMU, fuse, dead-reckon and send fixes");
    reckon::node::add_run_flags(run, f);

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
    calibrate->add_option("--method", cal_method, "--accel: six-position (default), ellipsoid, single-position, dance (the figure-eight); --mag: ellipsoid (default), minmax");
    calibrate->add_option("--output", cal_output, "calibration JSON to write; its other parts are kept");
    calibrate->add_option("--merge", cal_merge, "take the other parts from this file instead of from --output");
    calibrate->add_option("--duration", cal_duration_s, "seconds to record (accel: per orientation); default 10 / 4 / 30, or the emulated motion's length");
    calibrate->add_flag("--no-prompt", no_prompt, "do not wait for Enter before each step");
    add_imu_flags(calibrate, cf);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return parse_error_status(app, e);
    }
    try {
        if (run->parsed()) return run_node(reckon::node::merge_run_flags(*run, f));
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
