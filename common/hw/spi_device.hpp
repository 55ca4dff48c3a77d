#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <system_error>

namespace reckon::hw {

/// One SPI peripheral (bus and chip select). transfer() clocks `tx` out while clocking the
/// same number of bytes into `rx` (full duplex, chip select held for the whole transfer);
/// `rx.size()` must equal `tx.size()`.
class SpiDevice {
public:
    virtual ~SpiDevice() = default;
    virtual std::error_code transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) = 0;
    /// The device path ("/dev/spidev0.0") or, for an emulator, what it emulates.
    virtual std::string describe() const = 0;
};

/// Register access in the style of the SX127x and most SPI sensors: the first byte is the
/// address, with bit 7 set for a write.
inline std::error_code spi_write_registers(SpiDevice& spi, std::uint8_t first_reg, std::span<const std::uint8_t> values);
inline std::error_code spi_read_registers(SpiDevice& spi, std::uint8_t first_reg, std::span<std::uint8_t> out);

}  // namespace reckon::hw

#include "common/hw/spi_registers.hpp"
