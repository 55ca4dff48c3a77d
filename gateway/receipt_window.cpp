#include "gateway/receipt_window.hpp"

namespace reckon::gateway {

void ReceiptWindow::accept(std::uint32_t counter) noexcept {
    if (!newest_) {
        newest_ = counter;
        earlier_ = 0;
        return;
    }
    if (counter > *newest_) {
        const std::uint64_t shift = std::uint64_t{counter} - *newest_;
        // Shift in 64 bits: a shift of 32 or more is undefined on a 32-bit value. The old newest
        // becomes bit shift - 1; bits that fall off the top are older than the window.
        const std::uint64_t moved = shift >= 64 ? 0 : (std::uint64_t{earlier_} << shift);
        const std::uint64_t old_newest = shift <= 32 ? (std::uint64_t{1} << (shift - 1)) : 0;
        earlier_ = static_cast<std::uint32_t>((moved | old_newest) & 0xFFFFFFFFu);
        newest_ = counter;
        return;
    }
    if (counter < *newest_) {
        const std::uint32_t back = *newest_ - counter;  // >= 1
        if (back <= 32) earlier_ |= std::uint32_t{1} << (back - 1);
    }
}

std::optional<wire::v1::Receipt> ReceiptWindow::receipt() const noexcept {
    if (!newest_) return std::nullopt;
    wire::v1::Receipt r;
    r.newest_counter_low = static_cast<std::uint16_t>(*newest_ & 0xFFFFu);
    r.earlier = earlier_;
    return r;
}

}  // namespace reckon::gateway
