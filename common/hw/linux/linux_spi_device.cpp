#include "common/hw/linux/linux_spi_device.hpp"

#include "common/hw/hw_error.hpp"

#include <cerrno>
#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <system_error>

namespace reckon::hw {
namespace {

DeviceError spi_error(int err, const std::string& what, const std::string& path) {
    const std::error_code ec(err, std::system_category());
    std::string msg = describe_error(what, path, ec);
    if (err == ENOENT) msg += "; is SPI enabled (raspi-config, or dtparam=spi=on in config.txt)?";
    if (err == EACCES) msg += "; is the user in the spi group?";
    return DeviceError(ec, msg);
}

}  // namespace

LinuxSpiDevice::LinuxSpiDevice(std::string path, SpiSettings settings) : path_(std::move(path)), settings_(settings) {
    if (settings_.mode > 3) throw DeviceError(std::error_code(EINVAL, std::system_category()), path_ + ": SPI mode must be 0..3");
    if (settings_.speed_hz == 0) throw DeviceError(std::error_code(EINVAL, std::system_category()), path_ + ": SPI speed must be > 0 Hz");
    fd_ = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
    if (fd_ < 0) throw spi_error(errno, "open", path_);
    const auto check = [&](unsigned long request, void* arg, const char* what) {
        if (::ioctl(fd_, request, arg) < 0) {
            const int err = errno;
            ::close(fd_);
            fd_ = -1;
            throw spi_error(err, what, path_);
        }
    };
    std::uint8_t mode = settings_.mode;
    std::uint8_t bits = settings_.bits_per_word;
    std::uint32_t speed = settings_.speed_hz;
    check(SPI_IOC_WR_MODE, &mode, "setting SPI mode");
    check(SPI_IOC_WR_BITS_PER_WORD, &bits, "setting bits per word");
    check(SPI_IOC_WR_MAX_SPEED_HZ, &speed, "setting SPI speed");
}

LinuxSpiDevice::~LinuxSpiDevice() {
    if (fd_ >= 0) ::close(fd_);
}

std::error_code LinuxSpiDevice::transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) {
    if (tx.size() != rx.size()) return std::make_error_code(std::errc::invalid_argument);
    if (tx.empty()) return {};
    spi_ioc_transfer t{};
    t.tx_buf = reinterpret_cast<std::uintptr_t>(tx.data());
    t.rx_buf = reinterpret_cast<std::uintptr_t>(rx.data());
    t.len = static_cast<std::uint32_t>(tx.size());
    t.speed_hz = settings_.speed_hz;
    t.bits_per_word = settings_.bits_per_word;
    if (::ioctl(fd_, SPI_IOC_MESSAGE(1), &t) < 0) return {errno, std::system_category()};
    return {};
}

}  // namespace reckon::hw
