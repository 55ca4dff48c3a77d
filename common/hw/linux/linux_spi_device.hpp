#pragma once

#include "common/hw/spi_device.hpp"

#include <cstdint>
#include <string>

namespace reckon::hw {

struct SpiSettings {
    std::uint8_t mode = 0;              ///< SPI mode 0..3 (the SX127x uses mode 0)
    std::uint32_t speed_hz = 1'000'000;  ///< the SX127x allows up to 10 MHz
    std::uint8_t bits_per_word = 8;
};

/// A Linux spidev device (/dev/spidevB.C). Each transfer() is one SPI_IOC_MESSAGE(1) with chip
/// select held for its whole length.
class LinuxSpiDevice final : public SpiDevice {
public:
    /// Opens and configures the device. Throws std::system_error (code = errno) whose message
    /// names the path and what failed, e.g. "open on /dev/spidev0.0: No such file or directory
    /// (errno 2)"; a missing device hints at enabling SPI.
    explicit LinuxSpiDevice(std::string path, SpiSettings settings = {});
    ~LinuxSpiDevice() override;
    LinuxSpiDevice(const LinuxSpiDevice&) = delete;
    LinuxSpiDevice& operator=(const LinuxSpiDevice&) = delete;

    /// Errors are the errno of the ioctl (std::system_category); describe() names the device.
    std::error_code transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override;
    std::string describe() const override { return path_; }
    const SpiSettings& settings() const { return settings_; }

private:
    std::string path_;
    SpiSettings settings_;
    int fd_ = -1;
};

}  // namespace reckon::hw
