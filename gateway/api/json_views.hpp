#pragma once

#include "gateway/command_book.hpp"
#include "gateway/node_status.hpp"
#include "gateway/store/store.hpp"

#include <nlohmann/json.hpp>

#include <optional>

namespace reckon::gateway {

/// The JSON shapes of the REST API and the WebSocket feed (documented in docs/usage.md).
/// `status`: what the node last said over the air (nullptr: not heard since the gateway started).
nlohmann::json to_json(const NodeRow& n, const std::optional<CommandBook::Entry>& command,
                       const NodeStatus* status = nullptr);
nlohmann::json to_json(const TrackRow& t);
nlohmann::json to_json(const StoredFix& f);
nlohmann::json to_json(const CommandBook::Entry& e);
nlohmann::json to_json(const wire::v1::StatusReport& s, std::int64_t received_ms);

}  // namespace reckon::gateway
