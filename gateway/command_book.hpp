#pragma once

#include "common/wire/v1_messages.hpp"
#include "gateway/store/store.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace reckon::gateway {

/// The newest command asked of each node, until the node acknowledges it. Commands go down in
/// the receive window after each uplink (LoRaWAN class A style), repeated with the same seq
/// until the node's command_ack names it. Seqs come from the Store, so a restarted gateway never
/// reuses a number the node has already carried out (it would only be re-acked, not executed).
class CommandBook {
public:
    enum class State { pending, acked, refused };

    struct Entry {
        wire::v1::NodeCommand command;
        std::int64_t issued_ms = 0;
        State state = State::pending;
        std::int64_t acked_ms = 0;  ///< when the node's ack (done or refused) arrived
    };

    explicit CommandBook(Store& store) : store_(store) {}

    /// Queues a command for `node_id` under a new seq, replacing one not yet acked (the newest
    /// wish wins). Throws std::invalid_argument for an argument the command cannot carry (see
    /// wire::v1::encode_command) and StoreError for a node the database does not know.
    const Entry& issue(std::uint16_t node_id, wire::v1::CommandCode code, std::uint32_t argument, std::int64_t now_ms);

    /// The node's ack: marks the waiting command acked or refused when the seq is its own (an
    /// ack of an older, replaced command changes nothing), and raises the persisted seq so a
    /// number the node has used is never issued again.
    void on_ack(std::uint16_t node_id, const wire::v1::CommandAck& ack, std::int64_t now_ms);

    /// The command to send in the node's receive window, if one is waiting for its ack.
    std::optional<wire::v1::NodeCommand> pending(std::uint16_t node_id) const;

    std::optional<Entry> entry(std::uint16_t node_id) const;

    /// "start" / "stop" (as POST /api/nodes/{id}/record names them), "set_fix_interval",
    /// "set_estimator".
    static std::string action_name(wire::v1::CommandCode c);
    static std::string_view state_name(State s);

private:
    Store& store_;
    std::map<std::uint16_t, Entry> entries_;
};

}  // namespace reckon::gateway
