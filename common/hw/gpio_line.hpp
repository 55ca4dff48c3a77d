#pragma once

#include <chrono>
#include <string>
#include <system_error>

namespace reckon::hw {

enum class Edge { rising, falling, both };

/// One GPIO line (a reset output, or an interrupt input such as the SX127x DIO0 or the MPU's
/// INT). A line is requested either as an output or as an input with edge events when it is
/// opened; calling the other kind of operation returns hw::Errc::wrong_direction.
class GpioLine {
public:
    virtual ~GpioLine() = default;
    virtual std::error_code set(bool high) = 0;
    virtual std::error_code get(bool& high) = 0;
    /// Waits up to `timeout` for the edge the line was requested with. `fired` is true when an
    /// edge came (events that came before the call count: they are queued by the kernel), false
    /// on timeout; a timeout is not an error.
    virtual std::error_code wait_edge(std::chrono::nanoseconds timeout, bool& fired) = 0;
    /// "gpiochip0:17" or, for an emulator, what it emulates.
    virtual std::string describe() const = 0;
};

}  // namespace reckon::hw
