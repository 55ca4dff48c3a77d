#include "common/hw/linux/linux_gpio_line.hpp"

#include "common/hw/hw_error.hpp"

#include <gpiod.h>

#include <cerrno>
#include <charconv>
#include <ctime>
#include <system_error>

namespace reckon::hw {
namespace {

DeviceError gpio_error(int err, const std::string& what, const std::string& where) {
    const std::error_code ec(err ? err : EIO, std::system_category());
    return DeviceError(ec, describe_error(what, where, ec));
}

bool parse_offset(const std::string& s, unsigned& offset) {
    if (s.empty()) return false;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), offset);
    return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

LinuxGpioLine LinuxGpioLine::output(const GpioLineSpec& spec, bool initial_high) {
    return LinuxGpioLine(spec, true, initial_high, Edge::rising);
}

LinuxGpioLine LinuxGpioLine::input(const GpioLineSpec& spec, Edge edge) { return LinuxGpioLine(spec, false, false, edge); }

LinuxGpioLine::LinuxGpioLine(const GpioLineSpec& spec, bool output, bool initial_high, Edge edge)
    : output_(output), where_(spec.chip + ":" + spec.line) {
    if (spec.chip.empty()) throw gpio_error(EINVAL, "open chip", "(no chip given)");
    chip_ = ::gpiod_chip_open_lookup(spec.chip.c_str());
    if (!chip_) throw gpio_error(errno, "open chip", spec.chip);
    unsigned offset = 0;
    errno = 0;
    if (parse_offset(spec.line, offset)) {
        line_ = ::gpiod_chip_get_line(chip_, offset);
    } else {
        line_ = ::gpiod_chip_find_line(chip_, spec.line.c_str());
        if (!line_ && errno == 0) errno = ENOENT;
    }
    if (!line_) {
        const int err = errno;
        ::gpiod_chip_close(chip_);
        throw gpio_error(err, "find line", where_);
    }
    int r = 0;
    if (output) {
        r = ::gpiod_line_request_output(line_, spec.consumer.c_str(), initial_high ? 1 : 0);
    } else {
        switch (edge) {
            case Edge::rising: r = ::gpiod_line_request_rising_edge_events(line_, spec.consumer.c_str()); break;
            case Edge::falling: r = ::gpiod_line_request_falling_edge_events(line_, spec.consumer.c_str()); break;
            case Edge::both: r = ::gpiod_line_request_both_edges_events(line_, spec.consumer.c_str()); break;
        }
    }
    if (r < 0) {
        const int err = errno;
        ::gpiod_chip_close(chip_);  // releases the line too
        throw gpio_error(err, output ? "request output" : "request edge events", where_);
    }
}

LinuxGpioLine::LinuxGpioLine(LinuxGpioLine&& o) noexcept
    : chip_(o.chip_), line_(o.line_), output_(o.output_), where_(std::move(o.where_)) {
    o.chip_ = nullptr;
    o.line_ = nullptr;
}

LinuxGpioLine::~LinuxGpioLine() {
    if (line_) ::gpiod_line_release(line_);
    if (chip_) ::gpiod_chip_close(chip_);
}

std::error_code LinuxGpioLine::set(bool high) {
    if (!output_) return make_error_code(Errc::wrong_direction);
    if (::gpiod_line_set_value(line_, high ? 1 : 0) < 0) return {errno, std::system_category()};
    return {};
}

std::error_code LinuxGpioLine::get(bool& high) {
    const int v = ::gpiod_line_get_value(line_);
    if (v < 0) return {errno, std::system_category()};
    high = v != 0;
    return {};
}

std::error_code LinuxGpioLine::wait_edge(std::chrono::nanoseconds timeout, bool& fired) {
    fired = false;
    if (output_) return make_error_code(Errc::wrong_direction);
    if (timeout < std::chrono::nanoseconds(0)) timeout = std::chrono::nanoseconds(0);
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(timeout.count() / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(timeout.count() % 1'000'000'000);
    const int r = ::gpiod_line_event_wait(line_, &ts);
    if (r < 0) return {errno, std::system_category()};
    if (r == 0) return {};
    gpiod_line_event ev{};
    if (::gpiod_line_event_read(line_, &ev) < 0) return {errno, std::system_category()};
    fired = true;
    return {};
}

}  // namespace reckon::hw
