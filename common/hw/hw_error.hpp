#pragma once

#include <string>
#include <system_error>

namespace reckon::hw {

/// Failures the drivers and emulators report themselves (an OS call's failure keeps its errno in
/// std::system_category instead).
enum class Errc {
    wrong_chip = 1,       ///< an identity register read back an unexpected value
    no_data,              ///< a sensor did not signal new data in time
    timeout,              ///< a radio operation did not complete in time
    nack,                 ///< the device did not acknowledge (emulated NACK)
    wrong_direction,      ///< a GPIO input was driven or an output was waited on
    bad_argument,         ///< a configuration outside what the chip supports
    crc_error,            ///< a received radio packet failed its CRC
    busy,                 ///< the device is in a mode that does not allow the operation
};

const std::error_category& hw_category() noexcept;
std::error_code make_error_code(Errc e) noexcept;

/// "what on where: message (errno N)" for logs and exceptions.
std::string describe_error(const std::string& what, const std::string& where, std::error_code ec);

/// A device that could not be opened or set up: code() is the errno (or hw::Errc), what() the
/// whole sentence as given -- std::system_error would append the errno's text a second time.
class DeviceError : public std::system_error {
public:
    DeviceError(std::error_code ec, std::string message) : std::system_error(ec), message_(std::move(message)) {}
    const char* what() const noexcept override { return message_.c_str(); }

private:
    std::string message_;
};

}  // namespace reckon::hw

template <>
struct std::is_error_code_enum<reckon::hw::Errc> : std::true_type {};
