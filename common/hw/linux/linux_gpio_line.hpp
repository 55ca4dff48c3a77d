#pragma once

#include "common/hw/gpio_line.hpp"

#include <string>

struct gpiod_chip;
struct gpiod_line;

namespace reckon::hw {

/// Which line on which chip, and how to request it.
struct GpioLineSpec {
    std::string chip;   ///< "gpiochip0", "/dev/gpiochip0", "0" or a chip label (gpiod_chip_open_lookup)
    std::string line;   ///< an offset ("25") or a line name from the device tree ("GPIO25")
    std::string consumer = "reckon";
};

/// One line through libgpiod (the v1.6 API of Debian 12), requested either as an output with an
/// initial value or as an input with edge events.
class LinuxGpioLine final : public GpioLine {
public:
    /// Throws std::system_error (code = errno) naming the chip and line, e.g. "open chip on
    /// gpiochip9: No such file or directory (errno 2)".
    static LinuxGpioLine output(const GpioLineSpec& spec, bool initial_high);
    static LinuxGpioLine input(const GpioLineSpec& spec, Edge edge);

    LinuxGpioLine(LinuxGpioLine&& other) noexcept;
    LinuxGpioLine& operator=(LinuxGpioLine&&) = delete;
    LinuxGpioLine(const LinuxGpioLine&) = delete;
    LinuxGpioLine& operator=(const LinuxGpioLine&) = delete;
    ~LinuxGpioLine() override;

    std::error_code set(bool high) override;
    std::error_code get(bool& high) override;
    /// gpiod_line_event_wait, then gpiod_line_event_read of one event (others stay queued).
    std::error_code wait_edge(std::chrono::nanoseconds timeout, bool& fired) override;
    std::string describe() const override { return where_; }

private:
    LinuxGpioLine(const GpioLineSpec& spec, bool output, bool initial_high, Edge edge);
    gpiod_chip* chip_ = nullptr;
    gpiod_line* line_ = nullptr;
    bool output_ = false;
    std::string where_;
};

}  // namespace reckon::hw
