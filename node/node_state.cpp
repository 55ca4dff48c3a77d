#include "node/node_state.hpp"

#include "node/durable_file.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace reckon::node {
namespace {

constexpr std::string_view kFormat = "reckon-node-state";
constexpr std::uint64_t kCounterSpace = std::uint64_t{1} << 32;

std::uint64_t field(const nlohmann::json& j, const char* key, std::uint64_t max, const std::string& where) {
    if (!j.contains(key) || !j[key].is_number_unsigned() || j[key].get<std::uint64_t>() > max)
        throw std::runtime_error(where + ": \"" + key + "\" must be an integer 0.." + std::to_string(max));
    return j[key].get<std::uint64_t>();
}

}  // namespace

NodeStateFile::NodeStateFile(std::filesystem::path file, std::uint16_t node_id) : file_(std::move(file)), node_id_(node_id) {
    const std::string where = "node state file " + file_.string();
    std::error_code ec;
    if (std::filesystem::exists(file_, ec)) {
        std::ifstream in(file_);
        if (!in) throw std::runtime_error(where + ": cannot be read");
        std::stringstream text;
        text << in.rdbuf();
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(text.str());
        } catch (const nlohmann::json::parse_error&) {
            throw std::runtime_error(where + " is damaged (not JSON); it holds the frame counters, so starting afresh "
                                             "would reuse them: restore it, or provision a new key and delete it");
        }
        if (!j.is_object() || j.value("format", "") != kFormat) throw std::runtime_error(where + ": not a reckon-node state file");
        const auto id = field(j, "node_id", 65535, where);
        if (id != node_id_) {
            throw std::runtime_error(where + " belongs to node " + std::to_string(id) + ", not " + std::to_string(node_id_) +
                                     ": give each node its own --state-dir");
        }
        uplink_reserved_ = field(j, "uplink_counter_reserved", kCounterSpace, where);
        if (j.contains("downlink_counter") && !j["downlink_counter"].is_null())
            downlink_counter_ = static_cast<std::uint32_t>(field(j, "downlink_counter", kCounterSpace - 1, where));
        command_seq_ = static_cast<std::uint32_t>(field(j, "command_seq", kCounterSpace - 1, where));
        if (j.contains("command_refused")) {
            if (!j["command_refused"].is_boolean()) throw std::runtime_error(where + ": \"command_refused\" must be true or false");
            command_refused_ = j["command_refused"].get<bool>();
        }
        track_id_ = static_cast<std::uint16_t>(field(j, "track_id", 65535, where));
    }
    if (uplink_reserved_ >= kCounterSpace) {
        throw std::runtime_error(where + ": the uplink frame counter is used up (2^32 frames): provision a new key "
                                         "(reckon-gateway keygen) and delete this file");
    }
    first_uplink_ = static_cast<std::uint32_t>(uplink_reserved_);
    uplink_reserved_ = std::min(kCounterSpace, uplink_reserved_ + kReserveAhead);
    try {
        std::filesystem::create_directories(file_.parent_path().empty() ? "." : file_.parent_path());
        save();
    } catch (const std::exception& e) {
        throw std::runtime_error(where + ": " + e.what());
    }
}

void NodeStateFile::save() {
    nlohmann::ordered_json j;
    j["format"] = kFormat;
    j["node_id"] = node_id_;
    j["uplink_counter_reserved"] = uplink_reserved_;
    j["downlink_counter"] = downlink_counter_ ? nlohmann::ordered_json(*downlink_counter_) : nlohmann::ordered_json(nullptr);
    j["command_seq"] = command_seq_;
    j["command_refused"] = command_refused_;
    j["track_id"] = track_id_;
    replace_file_durably(file_, j.dump() + "\n");
}

void NodeStateFile::use_uplink_counter(std::uint32_t counter) {
    if (counter < uplink_reserved_) return;
    uplink_reserved_ = std::min(kCounterSpace, std::uint64_t{counter} + kReserveAhead);
    save();
}

void NodeStateFile::set_downlink_counter(std::uint32_t c) {
    downlink_counter_ = c;
    save();
}

void NodeStateFile::set_command(std::uint32_t seq, bool refused) {
    command_seq_ = seq;
    command_refused_ = refused;
    save();
}

std::uint16_t NodeStateFile::new_track_id() {
    track_id_ = static_cast<std::uint16_t>(track_id_ % 65535 + 1);
    save();
    return track_id_;
}

}  // namespace reckon::node
