#include "node/node_app.hpp"

#include "common/calib/calibration_json.hpp"
#include "common/config/mounting.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/nav/gyro_bias_prior.hpp"
#include "common/nav/pipelines.hpp"
#include "common/math/quaternion.hpp"
#include "common/wire/lora_airtime.hpp"

#include <boost/asio/ip/udp.hpp>
#include <boost/asio/post.hpp>

#include <cmath>
#include <ctime>
#include <fstream>
#include <sstream>
#include <iostream>
#include <numbers>
#include <stdexcept>

namespace reckon::node {

namespace asio = boost::asio;

namespace {

std::string utc_stamp() {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
    return buf;
}

Calibration load_calibration(const std::filesystem::path& file) {
    Calibration c;
    if (file.empty()) return c;
    std::ifstream in(file);
    if (!in) throw std::runtime_error("--calibration " + file.string() + ": cannot be read");
    std::stringstream text;
    text << in.rdbuf();
    try {
        from_json(nlohmann::json::parse(text.str()), c);
    } catch (const std::exception& e) {
        throw std::runtime_error("--calibration " + file.string() + ": " + e.what());
    }
    return c;
}

std::unique_ptr<NavPipeline> make_node_pipeline(const NodeConfig& c, const Calibration& calibration) {
    // validate() has checked every name, so nothing here can come back empty. A gyro-calibrated
    // unit weighs its starting rest against the calibration instead of replacing it.
    return make_pipeline(c.nav, build_estimator(c.algorithm, c.use_mag), *parse_vehicle(c.vehicle), c.rate_hz,
                         *parse_mounting_deg(c.mounting), gyro_bias_prior_sigma_rads(calibration));
}

hw::LoraRadioSetup radio_setup(const NodeConfig& c, asio::io_context& io) {
    if (c.radio == "sx127x") return hw::sx127x_radio_setup(c.lora, c.spi, c.gpiochip, c.radio_reset, c.radio_dio0);
    hw::LoraRadioSetup r;
    r.lora = c.lora;
    // The emulated radio binds any free port and has its gateway in range from the start.
    asio::ip::udp::resolver resolver(io);
    boost::system::error_code ec;
    const auto found = resolver.resolve(asio::ip::udp::v4(), c.air.host, std::to_string(c.air.port), ec);
    if (ec || found.empty()) throw std::runtime_error("--air " + to_string(c.air) + ": cannot resolve: " + ec.message());
    r.air_peers.push_back({found.begin()->endpoint().address().to_string(), c.air.port});
    return r;
}

// The class A receive window: long enough for the gateway to hear the uplink, decide and put a
// command frame on air (its time on air plus a margin for two hops through the operating system).
std::chrono::milliseconds receive_window(const LoraSettings& s) {
    const double air_s = time_on_air_s(hw::modulation_of(hw::lora_config_from(s)), wire::kCommandFrameSize);
    return std::chrono::milliseconds(static_cast<long>(std::ceil((1.5 * air_s + 0.08) * 1000.0)));
}

}  // namespace

NodeApp::NodeApp(asio::io_context& io, const NodeConfig& config, std::unique_ptr<ImuSource> imu)
    : io_(io),
      config_(config),
      imu_(std::move(imu)),
      calibration_(load_calibration(config.calibration)),
      navigator_(make_node_pipeline(config, calibration_)),
      recorder_(config.log_dir) {
    samples_per_fix_ = static_cast<std::uint64_t>(std::max(1.0, std::round(config_.rate_hz / config_.fix_rate_hz)));
}

NodeApp::~NodeApp() { stop(); }

void NodeApp::start() {
    try {
        radio_ = std::make_unique<hw::LoraRadio>(radio_setup(config_, io_));
    } catch (const std::exception& e) {
        throw std::runtime_error(std::string(config_.radio == "sx127x" ? "--radio sx127x: " : "--air: ") + e.what());
    }
    link_ = std::make_unique<hw::LoraLink>(radio_->transceiver(), hw::LoraLink::Mode::class_a,
                                           receive_window(config_.lora), 64, [this](hw::LoraPacket p) {
                                               if (p.crc_error) return;  // counted by the link
                                               asio::post(io_, [this, bytes = std::move(p.bytes)] { on_downlink(bytes); });
                                           });
    try {
        http_.emplace(io_, config_.http, [this](const HttpRequest& req) {
            return route_node_request(req, *this, config_.token);
        });
    } catch (const std::exception& e) {
        throw std::runtime_error("--http " + to_string(config_.http) + ": " + e.what());
    }
    link_->start();
    imu_status_ = imu_->status();
    sensor_thread_ = std::thread([this] { sensor_loop(); });
}

void NodeApp::stop() {
    if (stopped_) return;
    stopped_ = true;
    sensor_stop_ = true;
    if (sensor_thread_.joinable()) sensor_thread_.join();
    if (link_) link_->stop();
    recorder_.stop();
    if (http_) http_->stop();
}

void NodeApp::sensor_loop() {
    // The driver paces this loop: each read waits for the chip's data ready. After a failure
    // (a NACK comes back at once) wait a sample period, so a dead bus does not spin a core.
    const auto period = std::chrono::duration<double>(1.0 / config_.rate_hz);
    // The driver's counters reach /api/status twice a second, whatever the rate: building their
    // snapshot is not work for every sample.
    const auto status_every = static_cast<std::uint64_t>(std::max(1.0, config_.rate_hz / 2.0));
    std::uint64_t n = 0;
    while (!sensor_stop_) {
        ImuSample s;
        if (const auto ec = imu_->read(s)) {
            asio::post(io_, [this, what = ec.message(), st = imu_->status()] {
                imu_status_ = st;
                on_sensor_error(what);
            });
            std::this_thread::sleep_for(period);
            continue;
        }
        if (++n % status_every == 0) {
            asio::post(io_, [this, s, st = imu_->status()] {
                imu_status_ = st;
                on_sample(s);
            });
        } else {
            asio::post(io_, [this, s] { on_sample(s); });
        }
    }
}

void NodeApp::on_sensor_error(const std::string& what) {
    if (stopped_) return;
    ++sensor_errors_;
    // Say it once per outage, not once per sample period.
    if (last_sensor_error_.empty()) {
        const std::string detail = imu_status_.value("last_error", std::string());
        std::cerr << "reckon-node: IMU stopped answering: " << (detail.empty() ? what : detail) << "\n";
    }
    last_sensor_error_ = what;
}

void NodeApp::on_sample(const ImuSample& raw) {
    if (stopped_) return;
    if (!last_sensor_error_.empty()) {
        std::cerr << "reckon-node: IMU answering again\n";
        last_sensor_error_.clear();
    }
    ImuSample s = apply(calibration_, raw);
    if (!config_.use_mag) s.mag_uT.reset();
    const double dt = last_t_s_ ? s.t_s - *last_t_s_ : 0.0;
    last_t_s_ = s.t_s;
    navigator_->update(s, dt);
    recorder_.write(raw);  // the log keeps what the sensor said, so it can be re-calibrated later
    ++samples_;
    if (samples_ % samples_per_fix_ == 0) send_fix();
}

void NodeApp::send_fix() {
    const NavState& nav = navigator_->state();
    wire::FixFrame f;
    f.fix.node_id = config_.node_id;
    f.fix.track_id = track_id_;
    f.fix.seq = fix_seq_++;
    f.fix.t_s = nav.t_s;
    f.fix.pos_m = nav.pos_m;
    f.fix.vel_mps = nav.vel_mps;
    f.fix.q_body_to_enu = nav.q_body_to_enu;
    f.fix.stationary = nav.stationary;
    f.fix.recording = recorder_.active();
    f.acked_command_seq = acked_command_seq_;
    const auto bytes = wire::encode_fix(f);
    link_->send(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
}

void NodeApp::on_downlink(std::span<const std::uint8_t> frame) {
    wire::CommandFrame cmd;
    if (wire::decode_command(frame, cmd)) {
        ++frames_rejected_;
        return;
    }
    if (cmd.node_id != config_.node_id) return;  // addressed to another node
    ++commands_received_;
    // The gateway repeats a command until our fixes carry its sequence number: carry out each
    // number once, acknowledge it every time.
    if (cmd.command_seq == acked_command_seq_) return;
    const std::string failure =
        cmd.command == wire::Command::start_recording ? start_recording() : stop_recording();
    if (!failure.empty()) std::cerr << "reckon-node: command " << cmd.command_seq << " failed: " << failure << "\n";
    acked_command_seq_ = cmd.command_seq;
}

std::string NodeApp::start_recording() {
    try {
        ++track_id_;
        navigator_->restart_track();
        recorder_.start(config_.node_id, track_id_, utc_stamp());
        std::cerr << "reckon-node: recording track " << track_id_ << " to " << recorder_.file().string() << "\n";
        return {};
    } catch (const std::exception& e) {
        return e.what();
    }
}

std::string NodeApp::stop_recording() {
    if (recorder_.active()) {
        std::cerr << "reckon-node: stopped recording " << recorder_.file().string() << " ("
                  << recorder_.samples_written() << " samples)\n";
    }
    recorder_.stop();
    return {};
}

nlohmann::json NodeApp::status() const {
    const NavState& nav = navigator_->state();
    const EulerZyx e = to_euler_zyx(nav.q_body_to_enu);
    nlohmann::json j = {
        {"node_id", config_.node_id},
        {"imu", config_.imu},
        {"estimator", std::string(navigator_->estimator().name())},
        {"sample_rate_hz", config_.rate_hz},
        {"fix_rate_hz", config_.fix_rate_hz},
        {"t_s", nav.t_s},
        {"samples", samples_},
        {"track_id", track_id_},
        {"fix_seq", fix_seq_},
        {"recording", recorder_.active()},
        {"log_file", recorder_.active() ? recorder_.file().string() : std::string()},
        {"position_m", {nav.pos_m.x(), nav.pos_m.y(), nav.pos_m.z()}},
        {"velocity_mps", {nav.vel_mps.x(), nav.vel_mps.y(), nav.vel_mps.z()}},
        {"quaternion", {nav.q_body_to_enu.w(), nav.q_body_to_enu.x(), nav.q_body_to_enu.y(), nav.q_body_to_enu.z()}},
        {"yaw_deg", e.yaw_rad * 180.0 / std::numbers::pi},
        {"stationary", nav.stationary},
        {"imu_device", imu_->describe()},
        {"imu_ok", last_sensor_error_.empty()},
        {"imu_errors", sensor_errors_},
        {"imu_last_error", last_sensor_error_},
        {"imu_driver", imu_status_},
        {"radio", radio_ ? radio_->describe() : std::string()},
        {"frames_sent", link_ ? link_->stats().sent : 0},
        {"send_errors", link_ ? link_->stats().tx_errors : 0},
        {"frames_dropped", link_ ? link_->stats().dropped : 0},
        {"radio_last_error", link_ ? link_->stats().last_error : std::string()},
        {"commands_received", commands_received_},
        {"acked_command_seq", acked_command_seq_},
        {"downlink_rejected", frames_rejected_},
    };
    return j;
}

}  // namespace reckon::node
