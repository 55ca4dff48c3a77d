#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace reckon {

/// One estimator's number on the wire: the status frame's estimator id and the argument of the
/// set-estimator command (docs/wire-format.md, "Estimator ids").
struct EstimatorWireId {
    std::uint32_t id = 0;
    std::string_view name;  ///< registry name (estimator_registry.hpp)
};

/// Every estimator's fixed wire id, in id order. Ids are never reused or renumbered: nodes and
/// gateways of different builds talk to each other, so an id keeps its meaning for good. A new
/// estimator takes the next free id (one above the highest ever given).
std::span<const EstimatorWireId> estimator_wire_ids() noexcept;

/// The wire id of the estimator called `name`; std::nullopt for a name without one.
std::optional<std::uint32_t> estimator_wire_id(std::string_view name) noexcept;

/// The registry name wire id `id` stands for; std::nullopt for an id this build does not know
/// (an estimator of a newer build, or a corrupt frame).
std::optional<std::string_view> estimator_name_for_wire_id(std::uint32_t id) noexcept;

}  // namespace reckon
