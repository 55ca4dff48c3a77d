#include "common/hw/hw_error.hpp"

namespace reckon::hw {
namespace {

class HwCategory final : public std::error_category {
public:
    const char* name() const noexcept override { return "reckon-hw"; }
    std::string message(int v) const override {
        switch (static_cast<Errc>(v)) {
            case Errc::wrong_chip: return "unexpected chip identity";
            case Errc::no_data: return "no new data from the sensor";
            case Errc::timeout: return "operation timed out";
            case Errc::nack: return "device did not acknowledge";
            case Errc::wrong_direction: return "GPIO line requested in the other direction";
            case Errc::bad_argument: return "setting outside what the chip supports";
            case Errc::crc_error: return "packet CRC error";
            case Errc::busy: return "device busy";
        }
        return "unknown hardware error";
    }
};

}  // namespace

const std::error_category& hw_category() noexcept {
    static const HwCategory category;
    return category;
}

std::error_code make_error_code(Errc e) noexcept { return {static_cast<int>(e), hw_category()}; }

std::string describe_error(const std::string& what, const std::string& where, std::error_code ec) {
    std::string s = what + " on " + where + ": " + ec.message();
    if (ec.category() == std::system_category()) s += " (errno " + std::to_string(ec.value()) + ")";
    return s;
}

}  // namespace reckon::hw
