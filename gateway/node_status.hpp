#pragma once

#include "common/wire/v1_messages.hpp"

#include <cstdint>
#include <limits>
#include <map>
#include <optional>

namespace reckon::gateway {

/// What the gateway last learnt of a node over the air: its newest status report and the radio
/// figures of its newest accepted frame. In memory only: a status comes every 30 s or so, and
/// the database keeps what must survive (fixes, counters).
struct NodeStatus {
    std::optional<wire::v1::StatusReport> report;
    std::int64_t report_ms = 0;  ///< gateway wall clock when `report` arrived
    std::int64_t heard_ms = 0;   ///< newest accepted frame of any type
    double rssi_dbm = std::numeric_limits<double>::quiet_NaN();  ///< of that frame; NaN: unknown
    double snr_db = std::numeric_limits<double>::quiet_NaN();
};

/// The NodeStatus of every node heard since start; written by Ingest, read by the router, both
/// on the database thread.
class NodeStatusBook {
public:
    void on_heard(std::uint16_t node_id, std::int64_t now_ms, double rssi_dbm, double snr_db) {
        NodeStatus& s = nodes_[node_id];
        s.heard_ms = now_ms;
        s.rssi_dbm = rssi_dbm;
        s.snr_db = snr_db;
    }
    void on_status(std::uint16_t node_id, const wire::v1::StatusReport& report, std::int64_t now_ms) {
        NodeStatus& s = nodes_[node_id];
        s.report = report;
        s.report_ms = now_ms;
    }
    /// nullptr for a node not heard since start.
    const NodeStatus* find(std::uint16_t node_id) const {
        const auto it = nodes_.find(node_id);
        return it == nodes_.end() ? nullptr : &it->second;
    }

private:
    std::map<std::uint16_t, NodeStatus> nodes_;
};

}  // namespace reckon::gateway
