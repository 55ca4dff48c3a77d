// The first-contact search, rate-limited per node: forged first frames for a keyed node cannot
// buy kFirstContactRounds MICs each at will, and a node's genuine first frame still verifies.
// Times are plain milliseconds: nothing here reads a clock.
#include "common/wire/first_contact_limiter.hpp"
#include "common/wire/v1_verifier.hpp"

#include "wire_test_util.hpp"

#include <gtest/gtest.h>

namespace reckon::wire::v1 {
namespace first_contact_limiter_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

using testing::test_key;

std::vector<std::uint8_t> status_frame(std::uint32_t counter, std::uint16_t node = 7) {
    StatusReport s;
    s.sample_rate_hz = 100;
    return seal_frame(FrameType::status, node, counter, encode_status(s), test_key());
}

std::vector<std::uint8_t> forged(std::uint32_t counter, std::uint16_t node = 7) {
    auto f = status_frame(counter, node);
    f.back() ^= 0x01;
    return f;
}

KeyTable fresh_table() {
    KeyTable t;
    t[7] = {test_key(), std::nullopt};
    t[8] = {test_key(), std::nullopt};
    return t;
}

TEST(FirstContactLimiter, BurstThenTheRefillRatePerNode) {
    FirstContactLimiter limiter({2, 4});  // 2 per second, 4 at once
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(limiter.try_take(7, 1000)) << i;
    EXPECT_FALSE(limiter.try_take(7, 1000));
    EXPECT_TRUE(limiter.try_take(8, 1000));  // another node has its own bucket
    EXPECT_FALSE(limiter.try_take(7, 1499));  // 0.998 of a search refilled
    EXPECT_TRUE(limiter.try_take(7, 1500));
    EXPECT_FALSE(limiter.try_take(7, 1500));
    // A long silence refills the bucket to its size and no further.
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(limiter.try_take(7, 100'000'000)) << i;
    EXPECT_FALSE(limiter.try_take(7, 100'000'000));
    // A clock stepping back mints nothing.
    EXPECT_FALSE(limiter.try_take(7, 5000));
    EXPECT_FALSE(limiter.try_take(7, 5400));
    EXPECT_TRUE(limiter.try_take(7, 5500));
}

TEST(FirstContactLimiter, ForgedFirstFramesAreThrottledAfterTheBurst) {
    KeyTable t = fresh_table();
    FirstContactLimiter limiter({2, 4});
    int throttled = 0;
    for (std::uint32_t i = 0; i < 20; ++i) {
        const Verdict v = verify_frame(forged(70000 + i), Direction::uplink, t, &limiter, 1000);
        EXPECT_EQ(v.reason, RejectReason::mic);
        EXPECT_EQ(v.first_contact_throttled, i >= 4) << i;
        throttled += v.first_contact_throttled ? 1 : 0;
    }
    EXPECT_EQ(throttled, 16);
    EXPECT_FALSE(t[7].last_counter);
    // The other node's first contact is not affected.
    EXPECT_TRUE(verify_frame(status_frame(300000, 8), Direction::uplink, t, &limiter, 1000).accepted);
}

TEST(FirstContactLimiter, AGenuineFirstFrameStillVerifies) {
    KeyTable t = fresh_table();
    FirstContactLimiter limiter({2, 4});
    for (std::uint32_t i = 0; i < 10; ++i) (void)verify_frame(forged(i), Direction::uplink, t, &limiter, 1000);
    // In the first round (a node's first 65536 frames) it costs one MIC and is never throttled.
    const Verdict first = verify_frame(status_frame(12), Direction::uplink, t, &limiter, 1000);
    ASSERT_TRUE(first.accepted);
    EXPECT_EQ(first.counter, 12u);

    // Past the first round it needs a search: throttled while the bucket is empty, then found.
    KeyTable t2 = fresh_table();
    FirstContactLimiter drained({2, 4});
    for (int i = 0; i < 4; ++i) ASSERT_TRUE(drained.try_take(7, 1000));
    const Verdict early = verify_frame(status_frame(200000), Direction::uplink, t2, &drained, 1000);
    EXPECT_FALSE(early.accepted);
    EXPECT_TRUE(early.first_contact_throttled);
    EXPECT_FALSE(t2[7].last_counter);
    const Verdict later = verify_frame(status_frame(200001), Direction::uplink, t2, &drained, 1500);
    ASSERT_TRUE(later.accepted);
    EXPECT_EQ(later.counter, 200001u);
    // Once heard the node needs no search: its frames never touch the limiter again.
    for (std::uint32_t c = 200002; c < 200010; ++c)
        EXPECT_TRUE(verify_frame(status_frame(c), Direction::uplink, t2, &drained, 1500).accepted) << c;
}

TEST(FirstContactLimiter, WithoutALimiterTheSearchIsUnlimited) {
    KeyTable t = fresh_table();
    for (std::uint32_t i = 0; i < 10; ++i)
        EXPECT_FALSE(verify_frame(forged(70000 + i), Direction::uplink, t).first_contact_throttled);
    EXPECT_TRUE(verify_frame(status_frame(200000), Direction::uplink, t).accepted);
}

}  // namespace first_contact_limiter_test
}  // namespace reckon::wire::v1
