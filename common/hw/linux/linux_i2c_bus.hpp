#pragma once

#include "common/hw/i2c_bus.hpp"

#include <string>

namespace reckon::hw {

/// An I2C adapter through the kernel's i2c-dev interface (/dev/i2c-N; `modprobe i2c-dev`, on a
/// Raspberry Pi `dtparam=i2c_arm=on`). Each transfer is one I2C_RDWR ioctl: a write message
/// and a read message joined by a repeated start, as register reads need. Errors carry the errno
/// of the failing call; error_text() names the path as well.
class LinuxI2cBus final : public I2cBus {
public:
    explicit LinuxI2cBus(std::string path);
    ~LinuxI2cBus() override;
    LinuxI2cBus(const LinuxI2cBus&) = delete;
    LinuxI2cBus& operator=(const LinuxI2cBus&) = delete;

    /// Opens the device and checks that the adapter can do plain I2C transfers (I2C_FUNC_I2C).
    std::error_code open();
    void close() noexcept;
    bool is_open() const noexcept { return fd_ >= 0; }

    std::error_code transfer(std::uint8_t addr7, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override;
    std::string describe() const override { return path_; }
    /// The last failure in words: "opening on /dev/i2c-99: No such file or directory (errno 2)".
    const std::string& error_text() const noexcept { return error_text_; }

private:
    std::error_code fail(const char* what, int err);

    std::string path_;
    int fd_ = -1;
    std::string error_text_;
};

}  // namespace reckon::hw
