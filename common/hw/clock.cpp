#include "common/hw/clock.hpp"

#include <thread>

namespace reckon::hw {

std::chrono::nanoseconds SteadyClock::now() const {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch());
}

void SteadyClock::sleep_for(std::chrono::nanoseconds d) { std::this_thread::sleep_for(d); }

}  // namespace reckon::hw
