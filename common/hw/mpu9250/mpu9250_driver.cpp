#include "common/hw/mpu9250/mpu9250_driver.hpp"

#include "common/hw/hw_error.hpp"
#include "common/hw/mpu9250/ak8963_registers.hpp"
#include "common/hw/mpu9250/mpu9250_registers.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace reckon::hw {
namespace {

using namespace std::chrono_literals;
namespace reg = mpu9250;


std::string hex2(std::uint8_t v) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "0x%02X", static_cast<unsigned>(v));
    return buf;
}

std::int16_t be16(const std::uint8_t* p) {
    return static_cast<std::int16_t>(static_cast<std::uint16_t>((p[0] << 8) | p[1]));
}

std::int16_t le16(const std::uint8_t* p) {
    return static_cast<std::int16_t>(static_cast<std::uint16_t>((p[1] << 8) | p[0]));
}


}  // namespace

const char* chip_name(ImuChip chip) noexcept {
    switch (chip) {
        case ImuChip::mpu9250: return "MPU-9250";
        case ImuChip::mpu9255: return "MPU-9255";
        case ImuChip::mpu6500: return "MPU-6500";
        case ImuChip::unknown: break;
    }
    return "unknown";
}

Mpu9250::Mpu9250(I2cBus& bus, Clock& clock, const Mpu9250Config& config) : bus_(bus), clock_(clock), config_(config) {}

std::error_code Mpu9250::registers_for(const Mpu9250Config& c, RegisterValues& out, std::string& why) {
    // SMPLRT_DIV divides the 1 kHz internal rate by an integer 1..256: only those rates exist, so
    // any other is refused rather than silently changed (the fusion filters are told the rate).
    if (!(c.sample_rate_hz > 0.0) || !std::isfinite(c.sample_rate_hz)) {
        why = "sample rate must be positive";
        return make_error_code(Errc::bad_argument);
    }
    const double divisor = reg::INTERNAL_SAMPLE_RATE_HZ / c.sample_rate_hz;
    const long rounded = std::lround(divisor);
    if (rounded < 1 || rounded > 256 || std::abs(divisor - static_cast<double>(rounded)) > 1e-6 * divisor) {
        const long lo = std::clamp(static_cast<long>(std::floor(divisor)), 1L, 256L);
        const long hi = std::clamp(static_cast<long>(std::ceil(divisor)), 1L, 256L);
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "sample rate %.6g Hz is not 1000/(1+SMPLRT_DIV) Hz for SMPLRT_DIV 0..255; nearest: %.6g or %.6g Hz",
                      c.sample_rate_hz, reg::INTERNAL_SAMPLE_RATE_HZ / static_cast<double>(hi),
                      reg::INTERNAL_SAMPLE_RATE_HZ / static_cast<double>(lo));
        why = buf;
        return make_error_code(Errc::bad_argument);
    }
    out.smplrt_div = static_cast<std::uint8_t>(rounded - 1);

    std::uint8_t dlpf = 0;
    switch (c.dlpf_bandwidth_hz) {
        case 184: dlpf = reg::DLPF_CFG_184HZ; break;
        case 92: dlpf = reg::DLPF_CFG_92HZ; break;
        case 41: dlpf = reg::DLPF_CFG_41HZ; break;
        case 20: dlpf = reg::DLPF_CFG_20HZ; break;
        case 10: dlpf = reg::DLPF_CFG_10HZ; break;
        case 5: dlpf = reg::DLPF_CFG_5HZ; break;
        default:
            why = "DLPF bandwidth " + std::to_string(c.dlpf_bandwidth_hz) + " Hz not supported (184, 92, 41, 20, 10 or 5)";
            return make_error_code(Errc::bad_argument);
    }
    out.config = dlpf;
    // The accelerometer's DLPF settings 1..6 have about the same bandwidths as the gyro's.
    out.accel_config2 = dlpf;

    std::uint8_t gfs = 0;
    switch (c.gyro_range_dps) {
        case 250: gfs = 0; break;
        case 500: gfs = 1; break;
        case 1000: gfs = 2; break;
        case 2000: gfs = 3; break;
        default:
            why = "gyro range " + std::to_string(c.gyro_range_dps) + " dps not supported (250, 500, 1000 or 2000)";
            return make_error_code(Errc::bad_argument);
    }
    out.gyro_config = static_cast<std::uint8_t>(gfs << reg::GYRO_FS_SEL_SHIFT);  // Fchoice_b = 00: DLPF in use

    std::uint8_t afs = 0;
    switch (c.accel_range_g) {
        case 2: afs = 0; break;
        case 4: afs = 1; break;
        case 8: afs = 2; break;
        case 16: afs = 3; break;
        default:
            why = "accelerometer range " + std::to_string(c.accel_range_g) + " g not supported (2, 4, 8 or 16)";
            return make_error_code(Errc::bad_argument);
    }
    out.accel_config = static_cast<std::uint8_t>(afs << reg::ACCEL_FS_SEL_SHIFT);

    if (c.max_retries < 0 || c.max_retries > 10) {
        why = "max_retries " + std::to_string(c.max_retries) + " outside 0..10";
        return make_error_code(Errc::bad_argument);
    }
    if (c.i2c_address != reg::I2C_ADDRESS_AD0_LOW && c.i2c_address != reg::I2C_ADDRESS_AD0_HIGH) {
        why = "I2C address " + hex2(c.i2c_address) + " is not an MPU-9250's (0x68 with AD0 low, 0x69 with AD0 high)";
        return make_error_code(Errc::bad_argument);
    }
    if (c.data_ready == DataReadyMode::interrupt && c.int_line == nullptr) {
        why = "interrupt data-ready mode needs the INT line";
        return make_error_code(Errc::bad_argument);
    }
    if (!(c.data_ready_timeout_periods >= 1.0) || !std::isfinite(c.data_ready_timeout_periods)) {
        why = "data-ready timeout must be at least one sample period";
        return make_error_code(Errc::bad_argument);
    }
    return {};
}

std::string Mpu9250::where(std::uint8_t addr) const {
    const char* dev = addr == ak8963::I2C_ADDRESS ? "AK8963" : chip_name(identity_.chip);
    if (addr != ak8963::I2C_ADDRESS && identity_.chip == ImuChip::unknown) dev = "MPU-9250";
    return std::string(dev) + " at " + hex2(addr) + " on " + bus_.describe();
}

std::error_code Mpu9250::fail(std::error_code ec, const std::string& what) {
    status_.last_error = what;
    return ec;
}

std::error_code Mpu9250::transfer(std::uint8_t addr, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx,
                                  const char* what) {
    std::error_code ec;
    for (int attempt = 0; attempt <= config_.max_retries; ++attempt) {
        if (attempt > 0) ++status_.retries;
        ec = bus_.transfer(addr, tx, rx);
        if (!ec) return ec;
        ++status_.read_errors;
    }
    const int attempts = config_.max_retries + 1;
    return fail(ec, describe_error(std::string(what) + " (" + std::to_string(attempts) + " attempt" +
                                       (attempts == 1 ? "" : "s") + ")",
                                   where(addr), ec));
}

std::error_code Mpu9250::write(std::uint8_t addr, std::uint8_t r, std::uint8_t value, const char* what) {
    const std::uint8_t tx[2] = {r, value};
    return transfer(addr, tx, {}, what);
}

std::error_code Mpu9250::read_regs(std::uint8_t addr, std::uint8_t r, std::span<std::uint8_t> out, const char* what) {
    const std::uint8_t tx[1] = {r};
    return transfer(addr, tx, out, what);
}

std::error_code Mpu9250::init() {
    initialised_ = false;
    identity_ = {};
    RegisterValues rv;
    std::string why;
    if (auto ec = registers_for(config_, rv, why)) return fail(ec, "MPU-9250 configuration: " + why);
    const std::uint8_t a = config_.i2c_address;

    std::uint8_t who = 0;
    if (auto ec = read_regs(a, reg::WHO_AM_I, std::span(&who, 1), "reading WHO_AM_I")) return ec;
    identity_.who_am_i = who;
    switch (who) {
        case reg::WHO_AM_I_MPU9250: identity_.chip = ImuChip::mpu9250; break;
        case reg::WHO_AM_I_MPU9255: identity_.chip = ImuChip::mpu9255; break;
        case reg::WHO_AM_I_MPU6500: identity_.chip = ImuChip::mpu6500; break;
        default:
            return fail(make_error_code(Errc::wrong_chip),
                        "WHO_AM_I at " + hex2(a) + " on " + bus_.describe() + " read " + hex2(who) +
                            ", expected 0x71 (MPU-9250), 0x73 (MPU-9255) or 0x70 (MPU-6500): wrong chip or wrong address");
    }

    if (auto ec = write(a, reg::PWR_MGMT_1, reg::PWR_MGMT_1_H_RESET, "resetting (PWR_MGMT_1.H_RESET)")) return ec;
    clock_.sleep_for(std::chrono::milliseconds(reg::RESET_WAIT_MS));
    // Wake (SLEEP = 0) with the PLL as clock source: the gyro-referenced clock is more stable
    // than the internal oscillator.
    if (auto ec = write(a, reg::PWR_MGMT_1, reg::CLKSEL_AUTO_PLL, "waking (PWR_MGMT_1)")) return ec;
    if (auto ec = write(a, reg::PWR_MGMT_2, 0x00, "enabling all axes (PWR_MGMT_2)")) return ec;
    if (auto ec = write(a, reg::CONFIG, rv.config, "setting the DLPF (CONFIG)")) return ec;
    if (auto ec = write(a, reg::SMPLRT_DIV, rv.smplrt_div, "setting the rate (SMPLRT_DIV)")) return ec;
    if (auto ec = write(a, reg::GYRO_CONFIG, rv.gyro_config, "setting the gyro range (GYRO_CONFIG)")) return ec;
    if (auto ec = write(a, reg::ACCEL_CONFIG, rv.accel_config, "setting the accel range (ACCEL_CONFIG)")) return ec;
    if (auto ec = write(a, reg::ACCEL_CONFIG2, rv.accel_config2, "setting the accel DLPF (ACCEL_CONFIG2)")) return ec;
    // Bypass needs the MPU's own I2C master off.
    if (auto ec = write(a, reg::USER_CTRL, 0x00, "disabling the I2C master (USER_CTRL)")) return ec;
    // INT: active high, push-pull, a 50 us pulse per sample (not latched), so each sample is one
    // rising edge; BYPASS_EN puts the AK8963 on the host bus.
    if (auto ec = write(a, reg::INT_PIN_CFG, reg::INT_PIN_CFG_BYPASS_EN, "enabling bypass (INT_PIN_CFG)")) return ec;
    if (auto ec = write(a, reg::INT_ENABLE, reg::INT_ENABLE_RAW_RDY_EN, "enabling the data-ready interrupt (INT_ENABLE)"))
        return ec;
    // Let the PLL lock and the new rate and filters settle before the first sample is taken.
    clock_.sleep_for(10ms);

    rate_hz_ = reg::INTERNAL_SAMPLE_RATE_HZ / (1.0 + rv.smplrt_div);
    acc_mps2_per_lsb_ = reg::STANDARD_GRAVITY_MPS2 * config_.accel_range_g / 2.0 / reg::ACCEL_LSB_PER_G_2G;
    double gyro_lsb_per_dps = reg::GYRO_LSB_PER_DPS_250;
    switch (config_.gyro_range_dps) {
        case 500: gyro_lsb_per_dps = reg::GYRO_LSB_PER_DPS_500; break;
        case 1000: gyro_lsb_per_dps = reg::GYRO_LSB_PER_DPS_1000; break;
        case 2000: gyro_lsb_per_dps = reg::GYRO_LSB_PER_DPS_2000; break;
        default: break;
    }
    gyro_rads_per_lsb_ = std::numbers::pi / 180.0 / gyro_lsb_per_dps;

    if (identity_.chip == ImuChip::mpu6500) {
        identity_.note = "MPU-6500 has no magnetometer: running without one";
    } else if (!config_.use_magnetometer) {
        identity_.note = "magnetometer not used (configuration)";
    } else if (auto ec = init_magnetometer()) {
        return ec;
    }
    // Start from a clean slate: a sample latched during init, or its queued INT edge, would
    // otherwise be taken as new and stamped with the wrong time.
    std::uint8_t st = 0;
    if (auto ec = read_regs(a, reg::INT_STATUS, std::span(&st, 1), "clearing INT_STATUS")) return ec;
    if (config_.data_ready == DataReadyMode::interrupt) {
        bool fired = true;
        for (int i = 0; i < 64 && fired; ++i) {
            if (auto ec = config_.int_line->wait_edge(std::chrono::nanoseconds(0), fired))
                return fail(ec, describe_error("draining the data-ready edges", config_.int_line->describe(), ec));
        }
    }
    status_.consecutive_failures = 0;
    initialised_ = true;
    return {};
}

std::error_code Mpu9250::init_magnetometer() {
    const std::uint8_t m = ak8963::I2C_ADDRESS;
    std::uint8_t wia = 0;
    if (auto ec = read_regs(m, ak8963::WIA, std::span(&wia, 1), "reading the AK8963 WIA")) {
        status_.last_error += "; the magnetometer is missing or bypass failed (set use_magnetometer = false to run without it)";
        return ec;
    }
    identity_.ak8963_wia = wia;
    if (wia != ak8963::WIA_VALUE)
        return fail(make_error_code(Errc::wrong_chip), "AK8963 WIA at 0x0C on " + bus_.describe() + " read " + hex2(wia) +
                                                           ", expected 0x48");
    const auto mode_wait = std::chrono::microseconds(ak8963::MODE_CHANGE_WAIT_US);
    if (auto ec = write(m, ak8963::CNTL1, ak8963::MODE_POWER_DOWN, "powering down the AK8963")) return ec;
    clock_.sleep_for(mode_wait);
    if (auto ec = write(m, ak8963::CNTL1, ak8963::MODE_FUSE_ROM, "entering AK8963 fuse ROM mode")) return ec;
    clock_.sleep_for(mode_wait);
    if (auto ec = read_regs(m, ak8963::ASAX, identity_.asa, "reading the AK8963 ASA")) return ec;
    if (auto ec = write(m, ak8963::CNTL1, ak8963::MODE_POWER_DOWN, "leaving AK8963 fuse ROM mode")) return ec;
    clock_.sleep_for(mode_wait);
    if (auto ec = write(m, ak8963::CNTL1, static_cast<std::uint8_t>(ak8963::CNTL1_BIT_16 | ak8963::MODE_CONTINUOUS_2),
                        "starting AK8963 16-bit continuous mode 2"))
        return ec;
    clock_.sleep_for(mode_wait);
    for (int i = 0; i < 3; ++i) {
        identity_.asa_factor[static_cast<std::size_t>(i)] = ak8963::asa_factor(identity_.asa[static_cast<std::size_t>(i)]);
        mag_uT_per_lsb_[static_cast<std::size_t>(i)] = ak8963::UT_PER_LSB_16BIT * identity_.asa_factor[static_cast<std::size_t>(i)];
    }
    identity_.magnetometer = true;
    return {};
}

std::error_code Mpu9250::wait_data_ready(std::chrono::nanoseconds& t_ready) {
    const double period_s = 1.0 / rate_hz_;
    const auto timeout = seconds_to_ns(period_s * config_.data_ready_timeout_periods);
    if (config_.data_ready == DataReadyMode::interrupt) {
        const auto deadline = clock_.now() + timeout;
        for (;;) {
            const auto left = deadline - clock_.now();
            bool fired = false;
            if (auto ec = config_.int_line->wait_edge(std::max(left, std::chrono::nanoseconds(0)), fired)) {
                ++status_.read_errors;
                return fail(ec, describe_error("waiting for the data-ready edge", config_.int_line->describe(), ec));
            }
            if (!fired) break;
            const auto t_edge = clock_.now();
            // Edges queue up while the reader is late; INT_STATUS (cleared by this read) says
            // whether this one brought data not yet read, so no sample is delivered twice.
            std::uint8_t st = 0;
            if (auto ec = read_regs(config_.i2c_address, reg::INT_STATUS, std::span(&st, 1), "reading INT_STATUS")) return ec;
            if (st & reg::INT_STATUS_RAW_DATA_RDY_INT) {
                t_ready = t_edge;
                return {};
            }
            ++status_.stale_edges;
        }
    } else {
        // Poll ten times per period: late by at most a tenth of a period, and a few hundred bus
        // transactions a second at most.
        const auto poll_interval = seconds_to_ns(period_s / 10.0);
        const auto start = clock_.now();
        for (;;) {
            std::uint8_t st = 0;
            if (auto ec = read_regs(config_.i2c_address, reg::INT_STATUS, std::span(&st, 1), "reading INT_STATUS")) return ec;
            if (st & reg::INT_STATUS_RAW_DATA_RDY_INT) {
                t_ready = clock_.now();
                return {};
            }
            if (clock_.now() - start >= timeout) break;
            clock_.sleep_for(poll_interval);
        }
    }
    ++status_.data_ready_timeouts;
    char buf[64];
    std::snprintf(buf, sizeof buf, " (%.3g ms)", std::chrono::duration<double, std::milli>(timeout).count());
    return fail(make_error_code(Errc::no_data),
                "no data-ready from " + where(config_.i2c_address) + " within " +
                    std::to_string(config_.data_ready_timeout_periods).substr(0, 4) + " sample periods" + buf +
                    ": the sensor stopped producing data");
}

std::error_code Mpu9250::read(ImuSample& out) {
    if (!initialised_) return fail(make_error_code(Errc::busy), "MPU-9250 read before a successful init()");
    auto failed = [&](std::error_code ec) {
        ++status_.consecutive_failures;
        return ec;
    };
    std::chrono::nanoseconds t_ready{0};
    if (auto ec = wait_data_ready(t_ready)) return failed(ec);

    std::uint8_t raw[reg::MEASUREMENT_BYTES];
    if (auto ec = read_regs(config_.i2c_address, reg::ACCEL_XOUT_H, raw, "reading ACCEL_XOUT_H..GYRO_ZOUT_L"))
        return failed(ec);
    ImuSample s;
    s.t_s = std::chrono::duration<double>(t_ready).count();
    bool saturated = false;
    for (int i = 0; i < 3; ++i) {
        const std::int16_t acc = be16(raw + 2 * i);
        const std::int16_t gyro = be16(raw + 8 + 2 * i);
        saturated = saturated || std::abs(acc) >= 32767 || acc == -32768 || std::abs(gyro) >= 32767 || gyro == -32768;
        s.acc_mps2[i] = acc * acc_mps2_per_lsb_;
        s.gyro_rads[i] = gyro * gyro_rads_per_lsb_;
    }
    if (identity_.magnetometer) {
        if (auto ec = read_magnetometer(s)) return failed(ec);
    }
    if (saturated) ++status_.saturated_samples;
    ++status_.samples;
    if (s.mag_uT) ++status_.mag_samples;
    status_.consecutive_failures = 0;
    out = s;
    return {};
}

std::error_code Mpu9250::read_magnetometer(ImuSample& s) {
    const std::uint8_t m = ak8963::I2C_ADDRESS;
    std::uint8_t st1 = 0;
    if (auto ec = read_regs(m, ak8963::ST1, std::span(&st1, 1), "reading AK8963 ST1")) return ec;
    if (!(st1 & ak8963::ST1_DRDY)) return {};  // the AK8963 runs at 100 Hz: no new field yet
    std::uint8_t d[ak8963::DATA_BYTES_WITH_ST2];
    if (auto ec = read_regs(m, ak8963::HXL, d, "reading AK8963 HXL..ST2")) return ec;
    if (d[6] & ak8963::ST2_HOFL) {
        ++status_.mag_overflows;  // the field was beyond the sensor's range: the data is not valid
        return {};
    }
    const double mx = le16(d + 0) * mag_uT_per_lsb_[0];
    const double my = le16(d + 2) * mag_uT_per_lsb_[1];
    const double mz = le16(d + 4) * mag_uT_per_lsb_[2];
    // PS-MPU-9250A-01 figure "orientation of axes": the AK8963's x is the accelerometer's y, its
    // y the accelerometer's x, and its z points the other way.
    s.mag_uT = Eigen::Vector3d(my, mx, -mz);
    return {};
}

std::string Mpu9250::describe() const {
    std::string s = std::string(chip_name(identity_.chip)) + " (WHO_AM_I " + hex2(identity_.who_am_i) + ") at " +
                    hex2(config_.i2c_address) + " on " + bus_.describe();
    if (identity_.magnetometer) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "; AK8963 (WIA 0x%02X) ASA 0x%02X 0x%02X 0x%02X (x%.4f x%.4f x%.4f)",
                      static_cast<unsigned>(identity_.ak8963_wia), static_cast<unsigned>(identity_.asa[0]),
                      static_cast<unsigned>(identity_.asa[1]), static_cast<unsigned>(identity_.asa[2]),
                      identity_.asa_factor[0], identity_.asa_factor[1], identity_.asa_factor[2]);
        s += buf;
    } else if (!identity_.note.empty()) {
        s += "; " + identity_.note;
    }
    if (initialised_) {
        char buf[120];
        std::snprintf(buf, sizeof buf, "; %.6g Hz, DLPF %d Hz, +-%d g, +-%d dps", rate_hz_, config_.dlpf_bandwidth_hz,
                      config_.accel_range_g, config_.gyro_range_dps);
        s += buf;
    }
    return s;
}

}  // namespace reckon::hw
