#include "gateway/command_book.hpp"

namespace reckon::gateway {

const CommandBook::Entry& CommandBook::issue(std::uint16_t node_id, wire::v1::CommandCode code,
                                             std::uint32_t argument, std::int64_t now_ms) {
    Entry e;
    e.command.code = code;
    e.command.argument = argument;
    // Checked before a seq is spent: encode_command refuses what could never go on air.
    e.command.seq = 1;
    (void)wire::v1::encode_command(e.command);
    e.command.seq = store_.take_command_seq(node_id);
    e.issued_ms = now_ms;
    return entries_[node_id] = e;
}

void CommandBook::on_ack(std::uint16_t node_id, const wire::v1::CommandAck& ack, std::int64_t now_ms) {
    store_.note_command_seq(node_id, ack.seq);
    const auto it = entries_.find(node_id);
    if (it == entries_.end()) return;
    Entry& e = it->second;
    if (e.state != State::pending || e.command.seq != ack.seq) return;
    e.state = ack.result == wire::v1::AckResult::done ? State::acked : State::refused;
    e.acked_ms = now_ms;
}

std::optional<wire::v1::NodeCommand> CommandBook::pending(std::uint16_t node_id) const {
    const auto it = entries_.find(node_id);
    if (it == entries_.end() || it->second.state != State::pending) return std::nullopt;
    return it->second.command;
}

std::optional<CommandBook::Entry> CommandBook::entry(std::uint16_t node_id) const {
    const auto it = entries_.find(node_id);
    if (it == entries_.end()) return std::nullopt;
    return it->second;
}

std::string CommandBook::action_name(wire::v1::CommandCode c) {
    switch (c) {
        case wire::v1::CommandCode::start_recording: return "start";
        case wire::v1::CommandCode::stop_recording: return "stop";
        case wire::v1::CommandCode::set_fix_interval: return "set_fix_interval";
        case wire::v1::CommandCode::set_estimator: return "set_estimator";
    }
    return "unknown";
}

std::string_view CommandBook::state_name(State s) {
    switch (s) {
        case State::pending: return "pending";
        case State::acked: return "acked";
        case State::refused: return "refused";
    }
    return "pending";
}

}  // namespace reckon::gateway
