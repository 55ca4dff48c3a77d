#include "node/node_app.hpp"

#include "common/calib/calibration_json.hpp"
#include "common/config/mounting.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/estimator_wire_id.hpp"
#include "common/nav/gyro_bias_prior.hpp"
#include "common/nav/pipelines.hpp"
#include "common/math/quaternion.hpp"
#include "common/wire/lora_airtime.hpp"
#include "common/wire/v1_frame.hpp"
#include "node/node_key.hpp"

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
    return make_pipeline(c.nav, build_estimator(effective_algorithm(c), c.use_mag), *parse_vehicle(c.vehicle), c.rate_hz,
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

// The longest downlink v1 has: a command with a 3-byte node id, a 5-byte seq and a 5-byte
// argument: header 1 + id 3 + counter 2 + seq 5 + code 1 + argument 5 + MIC 4 (a receipt is 14).
constexpr std::size_t kLongestDownlinkBytes = 21;

// The class A receive window: long enough for the gateway to hear the uplink, decide and put the
// longest downlink on air (its time on air plus a margin for two hops through the operating system).
std::chrono::milliseconds receive_window(const LoraSettings& s) {
    const double air_s = time_on_air_s(hw::modulation_of(hw::lora_config_from(s)), kLongestDownlinkBytes);
    return std::chrono::milliseconds(static_cast<long>(std::ceil((1.5 * air_s + 0.08) * 1000.0)));
}

// The node id, from the key file unless given (then it must match).
NodeConfig with_key_identity(NodeConfig c, const wire::NodeKey& k) {
    c.node_id = k.node_id;
    return c;
}

std::filesystem::path state_file(const NodeConfig& c, const char* ext) {
    return c.effective_state_dir() / ("reckon-node-" + std::to_string(c.node_id) + ext);
}

wire::v1::UplinkSchedulerConfig scheduler_config(const NodeConfig& c, std::uint32_t first_counter) {
    wire::v1::UplinkSchedulerConfig s;
    s.node_id = c.node_id;
    s.region = *parse_radio_region(c.region);  // validate() has checked it
    s.modulation = hw::modulation_of(hw::lora_config_from(c.lora));
    s.fix_interval_s = std::max(1.0, std::round(c.rate_hz / c.fix_rate_hz)) / c.rate_hz;
    s.status_interval_s = c.status_interval_s;
    s.queue_limit = static_cast<std::size_t>(c.queue_limit);
    s.first_counter = first_counter;
    // A status is answered within its own time on air and the receive window after it.
    s.answer_timeout_s = time_on_air_s(s.modulation, 40) + receive_window(c.lora).count() / 1000.0 + 0.5;
    return s;
}

}  // namespace

NodeApp::NodeApp(asio::io_context& io, const NodeConfig& config, std::unique_ptr<ImuSource> imu)
    : io_(io),
      config_(config),
      imu_(std::move(imu)),
      calibration_(load_calibration(config.calibration)),
      key_(load_node_key(config.key, config.node_id_given ? std::optional<std::uint16_t>(config.node_id) : std::nullopt)),
      navigator_(make_node_pipeline(config, calibration_)),
      recorder_(config.log_dir),
      journal_(state_file(with_key_identity(config, key_), ".journal")),
      state_(state_file(with_key_identity(config, key_), ".state"), key_.node_id),
      scheduler_(scheduler_config(with_key_identity(config, key_), state_.first_uplink_counter())),
      tick_(io) {
    config_.node_id = key_.node_id;
    samples_per_fix_ = static_cast<std::uint64_t>(std::max(1.0, std::round(config_.rate_hz / config_.fix_rate_hz)));
    downlink_keys_[config_.node_id] = {key_.key, state_.downlink_counter()};
    // A restarted node's clock starts again at 0, so it opens a new track (the gateway tells
    // fixes apart by track and time).
    track_id_ = state_.new_track_id();
    // Fixes not delivered before the restart: the store-and-forward backlog, sent first.
    const auto kept = journal_.held();
    for (const wire::v1::HeldFix& f : kept) {
        const auto dropped = scheduler_.restore_fix(f);
        journal_.settle(dropped);
    }
    if (!kept.empty()) {
        std::cerr << "reckon-node " << config_.node_id << ": " << kept.size() << " fixes of earlier runs to send from "
                  << journal_.file().string() << "\n";
    }
    rx_window_ = receive_window(config_.lora);
    // The status frame names the estimator by its fixed wire id; one without an id is a defect of
    // this build (tests/common/estimator_wire_id_test.cpp), not something to report as another.
    const std::string_view running = navigator_->estimator().name();
    const auto wire_id = estimator_wire_id(running);
    if (!wire_id) throw std::logic_error("estimator " + std::string(running) + " has no wire id (common/fusion/estimator_wire_id.cpp)");
    estimator_id_ = *wire_id;
}

NodeApp::~NodeApp() { stop(); }

void NodeApp::start() {
    try {
        radio_ = std::make_unique<hw::LoraRadio>(radio_setup(config_, io_));
    } catch (const std::exception& e) {
        throw std::runtime_error(std::string(config_.radio == "sx127x" ? "--radio sx127x: " : "--air: ") + e.what());
    }
    link_ = std::make_unique<hw::LoraLink>(radio_->transceiver(), hw::LoraLink::Mode::class_a, rx_window_, 64,
                                           [this](hw::LoraPacket p) {
                                               if (p.crc_error) return;  // counted by the link
                                               asio::post(io_, [this, bytes = std::move(p.bytes)] { on_downlink(bytes); });
                                           });
    try {
        http_.emplace(
            io_, config_.http, [this](const HttpRequest& req) { return route_node_request(req, *this, config_.token); },
            static_cast<std::size_t>(config_.max_connections));
    } catch (const std::exception& e) {
        throw std::runtime_error("--http " + to_string(config_.http) + ": " + e.what());
    }
    link_->start();
    imu_status_ = imu_->status();
    sensor_thread_ = std::thread([this] { sensor_loop(); });
    schedule_tick();
}

void NodeApp::stop() {
    if (stopped_) return;
    stopped_ = true;
    sensor_stop_ = true;
    if (sensor_thread_.joinable()) sensor_thread_.join();
    tick_.cancel();
    if (link_) link_->stop();
    try {
        journal_.sync();
    } catch (const std::exception& e) {
        std::cerr << "reckon-node: " << e.what() << "\n";
    }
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
    if (const auto rejected = navigator_->mag_verdict()) {
        ++mag_judged_samples_;
        if (*rejected) ++mag_rejected_samples_;
        mag_disturbed_ = *rejected;
    }
    recorder_.write(raw);  // the log keeps what the sensor said, so it can be re-calibrated later
    ++samples_;
    if (samples_ % samples_per_fix_ == 0) make_fix();
}

double NodeApp::now_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

void NodeApp::storage_failed(const std::string& what) {
    ++storage_errors_;
    if (last_storage_error_ != what) std::cerr << "reckon-node: " << what << "\n";
    last_storage_error_ = what;
}

void NodeApp::make_fix() {
    const NavState& nav = navigator_->state();
    Fix f;
    f.node_id = config_.node_id;
    f.track_id = track_id_;
    f.t_s = nav.t_s;
    f.pos_m = nav.pos_m;
    f.vel_mps = nav.vel_mps;
    f.q_body_to_enu = nav.q_body_to_enu;
    f.stationary = nav.stationary;
    f.recording = recorder_.active();
    const wire::v1::HeldFix held{scheduler_.next_fix_id(), track_id_, f.recording, wire::v1::to_wire(f)};
    ++fixes_made_;
    // On disk first: a fix the scheduler holds is one a restart still knows.
    try {
        journal_.append(held);
    } catch (const std::exception& e) {
        storage_failed(e.what());
    }
    const auto dropped = scheduler_.add_fix(held.track_id, held.recording, held.fix);
    try {
        journal_.settle(dropped);
    } catch (const std::exception& e) {
        storage_failed(e.what());
    }
}

void NodeApp::schedule_tick() {
    tick_.expires_after(std::chrono::milliseconds(50));
    tick_.async_wait([this](const boost::system::error_code& ec) {
        if (ec || stopped_) return;
        on_tick();
        schedule_tick();
    });
}

// The budget books a frame from the moment it is handed over, so hand one only when the radio
// is done with the last one and its receive window: then it goes on air at once.
bool NodeApp::radio_idle(double now) {
    const auto st = link_->stats();
    if (st.sent + st.tx_errors + st.dropped < handed_to_radio_) {
        radio_done_at_s_.reset();
        return false;
    }
    if (!radio_done_at_s_) radio_done_at_s_ = now;
    return now >= *radio_done_at_s_ + rx_window_.count() / 1000.0;
}

wire::v1::StatusReport NodeApp::status_report() const {
    wire::v1::StatusReport s;
    s.recording = recorder_.active();
    s.track_id = track_id_;
    s.sample_rate_hz = static_cast<std::uint32_t>(std::lround(config_.rate_hz));
    s.fix_interval_10ms = static_cast<std::uint32_t>(std::lround(scheduler_.config().fix_interval_s * 100.0));
    s.estimator_id = estimator_id_;
    s.imu_errors = static_cast<std::uint32_t>(std::min<std::uint64_t>(sensor_errors_, 0xFFFFFFFFu));
    s.radio_errors = static_cast<std::uint32_t>(std::min<std::uint64_t>(link_ ? link_->stats().tx_errors : 0, 0xFFFFFFFFu));
    s.storage_errors = static_cast<std::uint32_t>(std::min<std::uint64_t>(storage_errors_, 0xFFFFFFFFu));
    // Only a node whose estimator uses the magnetometer has a verdict to report; the others send
    // the original layout (docs/wire-format.md).
    if (navigator_->estimator().uses_magnetometer()) {
        s.mag = wire::v1::MagStatus{mag_disturbed_,
                                    static_cast<std::uint32_t>(std::min<std::uint64_t>(mag_rejected_samples_, 0xFFFFFFFFu))};
    }
    return s;
}

void NodeApp::on_tick() {
    const double now = now_s();
    if (now - last_sync_s_ >= 1.0) {
        last_sync_s_ = now;
        try {
            journal_.sync();
        } catch (const std::exception& e) {
            storage_failed(e.what());
        }
    }
    if (!radio_idle(now)) return;
    auto frame = scheduler_.poll(now, status_report());
    if (!frame) return;
    try {
        // Persisted ahead before the counter is used: a crash never reuses one.
        state_.use_uplink_counter(frame->counter);
    } catch (const std::exception& e) {
        // Not sent: its fixes come back when a receipt shows the counter missing.
        storage_failed(e.what());
        return;
    }
    link_->send(wire::v1::seal_frame(frame->type, config_.node_id, frame->counter, frame->payload, key_.key, frame->form));
    ++handed_to_radio_;
    radio_done_at_s_.reset();
}

void NodeApp::on_downlink(std::span<const std::uint8_t> frame) {
    if (stopped_) return;
    const wire::v1::Verdict v = wire::v1::verify_frame(frame, wire::v1::Direction::downlink, downlink_keys_);
    if (!v.accepted) {
        // unknown_node also counts downlinks for the other nodes on the same channel.
        ++downlink_rejected_[std::string(wire::v1::reason_name(v.reason))];
        return;
    }
    ++downlinks_accepted_;
    try {
        state_.set_downlink_counter(v.counter);  // before acting on the frame
    } catch (const std::exception& e) {
        storage_failed(e.what());
        downlink_keys_[config_.node_id].last_counter = state_.downlink_counter();
        return;
    }
    scheduler_.on_authentic_downlink();
    if (const auto* r = std::get_if<wire::v1::Receipt>(&v.payload)) {
        const auto confirmed = scheduler_.on_receipt(*r);
        try {
            journal_.settle(confirmed);
        } catch (const std::exception& e) {
            storage_failed(e.what());
        }
    } else if (const auto* c = std::get_if<wire::v1::NodeCommand>(&v.payload)) {
        on_command(*c);
    }
}

void NodeApp::on_command(const wire::v1::NodeCommand& cmd) {
    ++commands_received_;
    // The gateway repeats a command until it hears the ack: carry out each seq once, ack it
    // every time (with the result it had).
    if (cmd.seq <= state_.command_seq()) {
        const bool refused = cmd.seq == state_.command_seq() && state_.command_refused();
        scheduler_.queue_ack({cmd.seq, refused ? wire::v1::AckResult::refused : wire::v1::AckResult::done});
        return;
    }
    const std::string failure = execute(cmd);
    if (!failure.empty()) std::cerr << "reckon-node: command " << cmd.seq << " refused: " << failure << "\n";
    try {
        state_.set_command(cmd.seq, !failure.empty());
    } catch (const std::exception& e) {
        storage_failed(e.what());
    }
    scheduler_.queue_ack({cmd.seq, failure.empty() ? wire::v1::AckResult::done : wire::v1::AckResult::refused});
}

std::string NodeApp::execute(const wire::v1::NodeCommand& cmd) {
    switch (cmd.code) {
        case wire::v1::CommandCode::start_recording: return start_recording();
        case wire::v1::CommandCode::stop_recording: return stop_recording();
        case wire::v1::CommandCode::set_fix_interval: return set_fix_interval(cmd.argument);
        case wire::v1::CommandCode::set_estimator: return set_estimator(cmd.argument);
    }
    return "unknown command";
}

std::string NodeApp::set_fix_interval(std::uint32_t ticks_10ms) {
    const double period_s = ticks_10ms * 0.01;
    // A fix is taken on a sample: the period is a whole number of sample periods, at most 50 Hz.
    const double samples = std::round(period_s * config_.rate_hz);
    if (ticks_10ms < 2 || samples < 1.0) {
        return "fix interval " + std::to_string(ticks_10ms * 10) + " ms is shorter than allowed (20 ms and one sample period)";
    }
    if (period_s > 86400.0) return "fix interval above a day";
    samples_per_fix_ = static_cast<std::uint64_t>(samples);
    scheduler_.set_fix_interval(samples / config_.rate_hz);
    std::cerr << "reckon-node: fix interval " << samples / config_.rate_hz << " s\n";
    return {};
}

std::string NodeApp::set_estimator(std::uint32_t id) {
    const auto name = estimator_name_for_wire_id(id);
    const EstimatorInfo* found = name ? find_estimator(*name) : nullptr;
    if (!found) return "estimator id " + std::to_string(id) + " unknown to this node (docs/wire-format.md, estimator ids)";
    const EstimatorInfo& info = *found;
    if (!config_.use_mag && !info.has_imu_variant()) return std::string(info.name) + " needs the magnetometer (node runs --no-mag)";
    NodeConfig c = config_;
    c.algorithm = std::string(info.name);
    std::unique_ptr<NavPipeline> p;
    try {
        p = make_node_pipeline(c, calibration_);
    } catch (const std::exception& e) {
        return e.what();
    }
    // The new pipeline starts from rest at the origin: that is a new track.
    config_ = c;
    navigator_ = std::move(p);
    mag_disturbed_ = false;  // the new pipeline has judged nothing yet; the counts go on
    estimator_id_ = id;
    last_t_s_.reset();
    const bool was_recording = recorder_.active();
    if (was_recording) return start_recording();  // a new track and a new raw log beside it
    try {
        track_id_ = state_.new_track_id();
    } catch (const std::exception& e) {
        storage_failed(e.what());
    }
    std::cerr << "reckon-node: estimator " << info.name << ", track " << track_id_ << "\n";
    return {};
}

std::string NodeApp::start_recording() {
    try {
        track_id_ = state_.new_track_id();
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
    const double now = now_s();
    const auto& st = scheduler_.stats();
    nlohmann::json rejected = nlohmann::json::object();
    for (const char* reason : {"malformed", "unknown_node", "mic", "replay"}) {
        const auto it = downlink_rejected_.find(reason);
        rejected[reason] = it == downlink_rejected_.end() ? 0 : it->second;
    }
    nlohmann::json j = {
        {"node_id", config_.node_id},
        {"imu", config_.imu},
        {"estimator", std::string(navigator_->estimator().name())},
        {"sample_rate_hz", config_.rate_hz},
        {"fix_rate_hz", 1.0 / scheduler_.config().fix_interval_s},
        {"t_s", nav.t_s},
        {"samples", samples_},
        {"track_id", track_id_},
        {"fixes_made", fixes_made_},
        {"recording", recorder_.active()},
        {"log_file", recorder_.active() ? recorder_.file().string() : std::string()},
        {"position_m", {nav.pos_m.x(), nav.pos_m.y(), nav.pos_m.z()}},
        {"velocity_mps", {nav.vel_mps.x(), nav.vel_mps.y(), nav.vel_mps.z()}},
        {"quaternion", {nav.q_body_to_enu.w(), nav.q_body_to_enu.x(), nav.q_body_to_enu.y(), nav.q_body_to_enu.z()}},
        {"yaw_deg", e.yaw_rad * 180.0 / std::numbers::pi},
        {"stationary", nav.stationary},
        {"mag_used", navigator_->estimator().uses_magnetometer()},
        {"mag_disturbed", mag_disturbed_},
        {"mag_rejected_samples", mag_rejected_samples_},
        {"mag_judged_samples", mag_judged_samples_},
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
        {"acked_command_seq", state_.command_seq()},
        {"downlinks_accepted", downlinks_accepted_},
        {"downlink_rejected", rejected},
        {"uplink_counter", scheduler_.next_counter()},
        {"uplink_counter_exhausted", scheduler_.counter_exhausted()},
        {"link", scheduler_.link_up(now) ? "up" : "down"},
        {"queue_depth", scheduler_.queue_depth()},
        {"fixes_pending", scheduler_.fixes_pending()},
        {"fixes_unconfirmed", scheduler_.fixes_unconfirmed()},
        {"fixes_confirmed", st.fixes_confirmed},
        {"fixes_resent", st.fixes_resent},
        {"fixes_backlogged", st.fixes_backlogged},
        {"fixes_dropped", st.fixes_dropped},
        {"batches_sent", st.batches_sent},
        {"short_counter_batches", st.short_counter_frames},
        {"wrapped_time_batches", st.wrapped_time_frames},
        {"statuses_sent", st.statuses_sent},
        {"acks_sent", st.acks_sent},
        {"receipts", st.receipts},
        {"duty_used_s", scheduler_.duty_used_s(now)},
        {"region", config_.region},
        {"status_interval_s", config_.status_interval_s},
        {"fix_interval_s", scheduler_.config().fix_interval_s},
        {"queue_limit", config_.queue_limit},
        {"state_dir", config_.effective_state_dir().string()},
        {"journal_bytes", journal_.file_bytes()},
        {"storage_errors", storage_errors_},
        {"storage_last_error", last_storage_error_},
    };
    const auto connections = http_ ? http_->connection_stats() : HttpServer::ConnectionStats{};
    j["connections_open"] = connections.open;
    j["connections_refused"] = connections.refused;
    j["accept_errors"] = connections.accept_errors;
    return j;
}

}  // namespace reckon::node
