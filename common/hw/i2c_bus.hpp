#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <system_error>

namespace reckon::hw {

/// An I2C bus master. One transfer is a write of `tx` then, with a repeated start, a read into
/// `rx` (either may be empty), addressed to the 7-bit address `addr7`. Errors carry the errno
/// of the failing call (std::system_category) or an hw::Errc; describe() names the device so
/// the caller can say which bus failed.
class I2cBus {
public:
    virtual ~I2cBus() = default;
    virtual std::error_code transfer(std::uint8_t addr7, std::span<const std::uint8_t> tx,
                                     std::span<std::uint8_t> rx) = 0;
    /// The device path ("/dev/i2c-1") or, for an emulator, what it emulates.
    virtual std::string describe() const = 0;
};

/// Reads `out.size()` consecutive registers from `first_reg` (a burst read).
inline std::error_code read_registers(I2cBus& bus, std::uint8_t addr7, std::uint8_t first_reg,
                                      std::span<std::uint8_t> out) {
    const std::uint8_t reg[1] = {first_reg};
    return bus.transfer(addr7, reg, out);
}

inline std::error_code read_register(I2cBus& bus, std::uint8_t addr7, std::uint8_t reg, std::uint8_t& value) {
    return read_registers(bus, addr7, reg, std::span<std::uint8_t>(&value, 1));
}

inline std::error_code write_register(I2cBus& bus, std::uint8_t addr7, std::uint8_t reg, std::uint8_t value) {
    const std::uint8_t tx[2] = {reg, value};
    return bus.transfer(addr7, tx, {});
}

}  // namespace reckon::hw
