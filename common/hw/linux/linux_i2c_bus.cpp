#include "common/hw/linux/linux_i2c_bus.hpp"

#include "common/hw/hw_error.hpp"

#include <cerrno>
#include <cstdio>
#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

namespace reckon::hw {

LinuxI2cBus::LinuxI2cBus(std::string path) : path_(std::move(path)) {}

LinuxI2cBus::~LinuxI2cBus() { close(); }

std::error_code LinuxI2cBus::fail(const char* what, int err) {
    const std::error_code ec(err, std::system_category());
    error_text_ = describe_error(what, path_, ec);
    return ec;
}

std::error_code LinuxI2cBus::open() {
    close();
    const int fd = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) return fail("opening", errno);
    unsigned long funcs = 0;
    if (::ioctl(fd, I2C_FUNCS, &funcs) < 0) {
        const int err = errno;
        ::close(fd);
        return fail("querying adapter functions (I2C_FUNCS)", err);
    }
    if (!(funcs & I2C_FUNC_I2C)) {
        ::close(fd);
        return fail("checking for combined transfers (I2C_FUNC_I2C, needed for I2C_RDWR)", EOPNOTSUPP);
    }
    fd_ = fd;
    error_text_.clear();
    return {};
}

void LinuxI2cBus::close() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
}

std::error_code LinuxI2cBus::transfer(std::uint8_t addr7, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) {
    if (fd_ < 0) return fail("transfer on a bus that is not open", EBADF);
    if (addr7 > 0x7F) return fail("transfer to an address wider than 7 bits", EINVAL);
    if (tx.size() > 0xFFFF || rx.size() > 0xFFFF) return fail("transfer longer than an I2C message", EMSGSIZE);
    i2c_msg msgs[2] = {};
    unsigned n = 0;
    if (!tx.empty()) {
        // The kernel only reads from a write message's buffer; the cast is the ABI's.
        msgs[n++] = i2c_msg{addr7, 0, static_cast<__u16>(tx.size()), const_cast<__u8*>(tx.data())};
    }
    if (!rx.empty()) msgs[n++] = i2c_msg{addr7, I2C_M_RD, static_cast<__u16>(rx.size()), rx.data()};
    if (n == 0) {
        // A zero-length write: the usual "is anybody there" probe.
        msgs[n++] = i2c_msg{addr7, 0, 0, nullptr};
    }
    i2c_rdwr_ioctl_data data{msgs, n};
    if (::ioctl(fd_, I2C_RDWR, &data) < 0) {
        char what[64];
        std::snprintf(what, sizeof what, "I2C_RDWR to 0x%02X", static_cast<unsigned>(addr7));
        return fail(what, errno);
    }
    return {};
}

}  // namespace reckon::hw
