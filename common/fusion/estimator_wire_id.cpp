#include "common/fusion/estimator_wire_id.hpp"

#include <array>

namespace reckon {

std::span<const EstimatorWireId> estimator_wire_ids() noexcept {
    // Ids 0-15 are the positions these estimators had in the name-sorted registry, which is what
    // nodes and gateways sent and obeyed before this table existed: keeping them keeps the
    // builds in the field meaning the same. Never renumber a line or reuse an id; a new estimator
    // takes the next free one (16). tests/common/estimator_wire_id_test.cpp pins this list.
    static constexpr std::array<EstimatorWireId, 16> table{{
        {0, "angular-rate"},
        {1, "aqua"},
        {2, "complementary"},
        {3, "davenport"},
        {4, "ekf"},
        {5, "famc"},
        {6, "flae"},
        {7, "fourati"},
        {8, "madgwick"},
        {9, "mahony"},
        {10, "oleq"},
        {11, "quest"},
        {12, "reckon"},
        {13, "roleq"},
        {14, "saam"},
        {15, "tilt"},
    }};
    return table;
}

std::optional<std::uint32_t> estimator_wire_id(std::string_view name) noexcept {
    for (const EstimatorWireId& e : estimator_wire_ids()) {
        if (e.name == name) return e.id;
    }
    return std::nullopt;
}

std::optional<std::string_view> estimator_name_for_wire_id(std::uint32_t id) noexcept {
    // A search, not an index: the id comes off the air, and ids may have gaps once one is retired.
    for (const EstimatorWireId& e : estimator_wire_ids()) {
        if (e.id == id) return e.name;
    }
    return std::nullopt;
}

}  // namespace reckon
