#include "gateway/api/json_views.hpp"

#include "common/fusion/estimator_wire_id.hpp"

#include <cmath>
#include <string>

namespace reckon::gateway {
namespace {

// JSON has no NaN: a component the node could not compute is sent as null.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// The registry name of the estimator with wire id `id`, or null for an id this build does not
/// know (the key "estimator_id" beside it still shows the number).
nlohmann::json estimator_name(std::uint32_t id) {
    const auto name = estimator_name_for_wire_id(id);
    if (!name) return nullptr;
    return std::string(*name);
}

}  // namespace

nlohmann::json to_json(const CommandBook::Entry& e) {
    nlohmann::json j = {{"action", CommandBook::action_name(e.command.code)},
                        {"seq", e.command.seq},
                        {"state", CommandBook::state_name(e.state)},
                        {"issued_ms", e.issued_ms},
                        {"acked_ms", e.state != CommandBook::State::pending ? nlohmann::json(e.acked_ms)
                                                                              : nlohmann::json(nullptr)}};
    if (e.command.code == wire::v1::CommandCode::set_fix_interval) {
        j["fix_interval_s"] = e.command.argument / 100.0;
    } else if (e.command.code == wire::v1::CommandCode::set_estimator) {
        j["estimator"] = estimator_name(e.command.argument);
        j["estimator_id"] = e.command.argument;
    }
    return j;
}

nlohmann::json to_json(const wire::v1::StatusReport& s, std::int64_t received_ms) {
    return {{"received_ms", received_ms},
            {"battery_percent", s.battery_percent ? nlohmann::json(*s.battery_percent) : nlohmann::json(nullptr)},
            {"recording", s.recording},
            {"track_id", s.track_id},
            {"sample_rate_hz", s.sample_rate_hz},
            {"fix_interval_s", s.fix_interval_10ms / 100.0},
            {"estimator", estimator_name(s.estimator_id)},
            {"estimator_id", s.estimator_id},
            {"queue_depth", s.queue_depth},
            {"imu_errors", s.imu_errors},
            {"radio_errors", s.radio_errors},
            {"storage_errors", s.storage_errors},
            // null: the node's report carries no magnetometer state (an older node, or an
            // estimator without the magnetometer).
            {"mag_disturbed", s.mag ? nlohmann::json(s.mag->disturbed) : nlohmann::json(nullptr)},
            {"mag_rejected_samples", s.mag ? nlohmann::json(s.mag->rejected_samples) : nlohmann::json(nullptr)}};
}

nlohmann::json to_json(const NodeRow& n, const std::optional<CommandBook::Entry>& command, const NodeStatus* status) {
    nlohmann::json link = nullptr;
    nlohmann::json report = nullptr;
    if (status != nullptr) {
        link = {{"heard_ms", status->heard_ms}, {"rssi_dbm", number(status->rssi_dbm)}, {"snr_db", number(status->snr_db)}};
        if (status->report) report = to_json(*status->report, status->report_ms);
    }
    return {{"id", n.id},
            {"first_seen_ms", n.first_seen_ms},
            {"last_seen_ms", n.last_seen_ms},
            {"recording", n.recording},
            {"current_track_id", n.current_track_id},
            {"fix_count", n.fix_count},
            {"command", command ? to_json(*command) : nlohmann::json(nullptr)},
            {"status", report},
            {"link", link}};
}

nlohmann::json to_json(const TrackRow& t) {
    return {{"id", t.id},
            {"node_id", t.node_id},
            {"node_track", t.node_track},
            {"started_ms", t.started_ms},
            {"last_ms", t.last_ms},
            {"fix_count", t.fix_count},
            {"recording", t.recording}};
}

nlohmann::json to_json(const StoredFix& s) {
    const Fix& f = s.fix;
    return {{"node_id", f.node_id},
            {"track_id", s.track_id},
            {"seq", f.seq},
            {"t_s", number(f.t_s)},
            {"x", number(f.pos_m.x())},
            {"y", number(f.pos_m.y())},
            {"z", number(f.pos_m.z())},
            {"vx", number(f.vel_mps.x())},
            {"vy", number(f.vel_mps.y())},
            {"vz", number(f.vel_mps.z())},
            {"qw", number(f.q_body_to_enu.w())},
            {"qx", number(f.q_body_to_enu.x())},
            {"qy", number(f.q_body_to_enu.y())},
            {"qz", number(f.q_body_to_enu.z())},
            {"stationary", f.stationary},
            {"recording", f.recording},
            {"received_ms", s.received_ms}};
}

}  // namespace reckon::gateway
