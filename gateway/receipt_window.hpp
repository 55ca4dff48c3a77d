#pragma once

#include "common/wire/v1_messages.hpp"

#include <cstdint>
#include <optional>

namespace reckon::gateway {

/// Which of one node's recent uplink counters the gateway accepted, as a receipt tells it: the
/// newest accepted counter and a bitmap of the 32 before it. Kept in memory only (contract: after
/// a gateway restart the node re-sends a few batches, which dedup absorbs).
class ReceiptWindow {
public:
    /// Records an accepted counter. The verifier accepts only counters above the last accepted
    /// one, so `counter` is normally the new newest; an older one (not expected) sets its bit if
    /// it is still inside the window.
    void accept(std::uint32_t counter) noexcept;

    /// The receipt to send; std::nullopt before any counter was accepted.
    std::optional<wire::v1::Receipt> receipt() const noexcept;

    std::optional<std::uint32_t> newest() const noexcept { return newest_; }

private:
    std::optional<std::uint32_t> newest_;
    std::uint32_t earlier_ = 0;  ///< bit i: newest - 1 - i accepted
};

}  // namespace reckon::gateway
