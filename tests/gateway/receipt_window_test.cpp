#include "gateway/receipt_window.hpp"

#include <gtest/gtest.h>

namespace reckon::gateway {
namespace {

TEST(ReceiptWindow, EmptyUntilTheFirstCounter) {
    ReceiptWindow w;
    EXPECT_FALSE(w.receipt());
    w.accept(70000);
    ASSERT_TRUE(w.receipt());
    EXPECT_EQ(w.receipt()->newest_counter_low, 70000 - 65536);
    EXPECT_EQ(w.receipt()->earlier, 0u);
}

TEST(ReceiptWindow, BitsFollowTheNewestCounter) {
    ReceiptWindow w;
    w.accept(10);
    w.accept(11);
    EXPECT_EQ(w.receipt()->earlier, 0b1u);  // 10
    w.accept(14);  // 12, 13 lost: bit 0 = 13, bit 1 = 12, bit 2 = 11, bit 3 = 10
    EXPECT_EQ(w.receipt()->earlier, (1u << 2) | (1u << 3));
    w.accept(12);  // late (not expected from the verifier): sets its bit
    EXPECT_EQ(w.receipt()->earlier, (1u << 1) | (1u << 2) | (1u << 3));
}

TEST(ReceiptWindow, LargeJumpsClearTheWindowWithoutUndefinedShifts) {
    ReceiptWindow w;
    w.accept(100);
    w.accept(132);  // 100 is bit 31, the oldest the window holds
    EXPECT_EQ(w.receipt()->earlier, 1u << 31);
    w.accept(165);  // 132 is 33 back: out of the window
    EXPECT_EQ(w.receipt()->earlier, 0u);
    w.accept(166);
    w.accept(166u + 40000u);
    EXPECT_EQ(w.receipt()->earlier, 0u);
    EXPECT_EQ(*w.newest(), 40166u);
}

}  // namespace
}  // namespace reckon::gateway
