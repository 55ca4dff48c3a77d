#pragma once

#include <chrono>

#include <cmath>
#include <cstdint>

namespace reckon::hw {

/// A duration in seconds as the clock's nanoseconds, rounded to the nearest.
inline std::chrono::nanoseconds seconds_to_ns(double s) {
    return std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(s * 1e9)));
}

/// Time as the drivers see it: reset pulses, start-up delays and timeouts. Injected so that
/// tests over emulators run on a manual clock and never really sleep.
class Clock {
public:
    virtual ~Clock() = default;
    virtual std::chrono::nanoseconds now() const = 0;
    virtual void sleep_for(std::chrono::nanoseconds d) = 0;
};

/// The real thing: std::chrono::steady_clock and std::this_thread::sleep_for.
class SteadyClock final : public Clock {
public:
    std::chrono::nanoseconds now() const override;
    void sleep_for(std::chrono::nanoseconds d) override;
};

/// A clock that moves only when told (sleep_for advances it at once): for tests.
class ManualClock final : public Clock {
public:
    std::chrono::nanoseconds now() const override { return now_; }
    void sleep_for(std::chrono::nanoseconds d) override { now_ += d; }
    void advance(std::chrono::nanoseconds d) { now_ += d; }

private:
    std::chrono::nanoseconds now_{0};
};

}  // namespace reckon::hw
