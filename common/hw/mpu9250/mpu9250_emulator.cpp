#include "common/hw/mpu9250/mpu9250_emulator.hpp"

#include "common/hw/hw_error.hpp"
#include "common/hw/mpu9250/ak8963_registers.hpp"
#include "common/hw/mpu9250/mpu9250_registers.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace reckon::hw {
namespace {

namespace reg = mpu9250;
/// The kernel keeps 16 GPIO events per line; older ones are dropped.
constexpr int kMaxQueuedEdges = 16;

std::int16_t saturate(double counts) {
    // The ADCs clip at full scale; +-32767 keeps the clipping symmetric.
    const double r = std::round(counts);
    return static_cast<std::int16_t>(std::clamp(r, -32767.0, 32767.0));
}

void put_be16(std::uint8_t* p, std::int16_t v) {
    const auto u = static_cast<std::uint16_t>(v);
    p[0] = static_cast<std::uint8_t>(u >> 8);
    p[1] = static_cast<std::uint8_t>(u & 0xFF);
}

void put_le16(std::uint8_t* p, std::int16_t v) {
    const auto u = static_cast<std::uint16_t>(v);
    p[0] = static_cast<std::uint8_t>(u & 0xFF);
    p[1] = static_cast<std::uint8_t>(u >> 8);
}

bool is_read_only(std::uint8_t r) {
    // Interrupt status, the sensor and external-sensor data (0x3A..0x60), FIFO count, WHO_AM_I.
    return (r >= reg::INT_STATUS && r <= 0x60) || r == 0x72 || r == 0x73 || r == reg::WHO_AM_I;
}

}  // namespace

class Mpu9250Emulator::IntLine final : public GpioLine {
public:
    explicit IntLine(Mpu9250Emulator& emu) : emu_(emu) {}
    std::error_code set(bool) override { return make_error_code(Errc::wrong_direction); }
    std::error_code get(bool& high) override {
        emu_.advance();
        const std::uint8_t cfg = emu_.mpu_[reg::INT_PIN_CFG];
        // Latched: active while the status is set; pulsed: the 50 us pulse is never seen.
        bool active = (cfg & reg::INT_PIN_CFG_LATCH_INT_EN) && (emu_.mpu_[reg::INT_STATUS] & reg::INT_STATUS_RAW_DATA_RDY_INT);
        high = (cfg & reg::INT_PIN_CFG_ACTL) ? !active : active;
        return {};
    }
    std::error_code wait_edge(std::chrono::nanoseconds timeout, bool& fired) override {
        Clock& clock = emu_.clock_;
        const auto deadline = clock.now() + std::max(timeout, std::chrono::nanoseconds(0));
        for (;;) {
            emu_.advance();
            if (emu_.pending_edges_ > 0) {
                --emu_.pending_edges_;
                fired = true;
                return {};
            }
            const auto now = clock.now();
            const auto next = emu_.next_sample_time();
            const bool edge_expected = next && !emu_.stuck_ && (emu_.mpu_[reg::INT_ENABLE] & reg::INT_ENABLE_RAW_RDY_EN);
            if (!edge_expected || *next > deadline) {
                if (deadline > now) clock.sleep_for(deadline - now);
                emu_.advance();
                fired = emu_.pending_edges_ > 0;
                if (fired) --emu_.pending_edges_;
                return {};
            }
            if (*next > now) clock.sleep_for(*next - now);
        }
    }
    std::string describe() const override { return "emulated MPU-9250 INT pin"; }

private:
    Mpu9250Emulator& emu_;
};

Mpu9250Emulator::Mpu9250Emulator(Clock& clock, Source source, const Mpu9250EmulatorConfig& config)
    : clock_(clock), source_(std::move(source)), config_(config), int_line_(std::make_unique<IntLine>(*this)) {
    reset_mpu();
    reset_until_ = clock_.now();  // powered up long ago
    restart_schedule(reset_until_);
    reset_ak();
}

Mpu9250Emulator::~Mpu9250Emulator() = default;

GpioLine& Mpu9250Emulator::int_line() { return *int_line_; }

// The bus's name, as a device path would be: the driver adds the chip and address itself.
std::string Mpu9250Emulator::describe() const { return "emulated I2C bus"; }

void Mpu9250Emulator::set_stuck(bool on) {
    if (stuck_ && !on) {
        stuck_ = false;
        restart_schedule(clock_.now());
    }
    if (on) advance();  // what was due before the fault is still served
    stuck_ = on;
}

double Mpu9250Emulator::output_rate_hz() const {
    return reg::INTERNAL_SAMPLE_RATE_HZ / (1.0 + mpu_[reg::SMPLRT_DIV]);
}

void Mpu9250Emulator::reset_mpu() {
    mpu_.fill(0);
    mpu_[reg::PWR_MGMT_1] = reg::PWR_MGMT_1_RESET_VALUE;
    pending_edges_ = 0;
    mpu_ptr_ = 0;
}

void Mpu9250Emulator::reset_ak() {
    ak_.fill(0);
    ak_reading_ = false;
    ak_ptr_ = 0;
    mag_taken_ = 0;
}

void Mpu9250Emulator::restart_schedule(ns origin) {
    schedule_origin_ = origin;
    schedule_taken_ = 0;
}

bool Mpu9250Emulator::awake() const { return !(mpu_[reg::PWR_MGMT_1] & reg::PWR_MGMT_1_SLEEP); }

bool Mpu9250Emulator::bypass() const {
    return (mpu_[reg::INT_PIN_CFG] & reg::INT_PIN_CFG_BYPASS_EN) && !(mpu_[reg::USER_CTRL] & reg::USER_CTRL_I2C_MST_EN);
}

std::optional<Mpu9250Emulator::ns> Mpu9250Emulator::next_sample_time() const {
    if (!awake() || stuck_) return std::nullopt;
    // 1 kHz / (1 + SMPLRT_DIV): the period is exactly (1 + SMPLRT_DIV) ms.
    const ns period = std::chrono::milliseconds(1 + mpu_[reg::SMPLRT_DIV]);
    return schedule_origin_ + period * static_cast<std::int64_t>(schedule_taken_ + 1);
}

std::optional<Mpu9250Emulator::ns> Mpu9250Emulator::next_mag_time() const {
    if (!config_.magnetometer || config_.who_am_i == reg::WHO_AM_I_MPU6500) return std::nullopt;
    const std::uint8_t mode = ak_[ak8963::CNTL1] & ak8963::CNTL1_MODE_MASK;
    ns period{0};
    if (mode == ak8963::MODE_CONTINUOUS_2) period = std::chrono::milliseconds(10);
    else if (mode == ak8963::MODE_CONTINUOUS_1) period = std::chrono::milliseconds(125);
    else if (mode == ak8963::MODE_SINGLE) period = std::chrono::milliseconds(8);  // one measurement, then power-down
    else return std::nullopt;
    return mag_origin_ + period * static_cast<std::int64_t>(mag_taken_ + 1);
}

void Mpu9250Emulator::advance() {
    const ns now = clock_.now();
    if (now < reset_until_) return;
    for (;;) {
        const auto ts = next_sample_time();
        const auto tm = next_mag_time();
        const bool sample_due = ts && *ts <= now;
        const bool mag_due = tm && *tm <= now;
        if (!sample_due && !mag_due) return;
        if (sample_due && (!mag_due || *ts <= *tm)) {
            ++schedule_taken_;
            take_sample();
        } else {
            ++mag_taken_;
            take_mag_measurement();
        }
    }
}

void Mpu9250Emulator::take_sample() {
    latest_ = source_ ? source_() : ImuSample{};
    if (latest_.mag_uT) latest_field_uT_ = *latest_.mag_uT;
    ++samples_taken_;

    const int afs = (mpu_[reg::ACCEL_CONFIG] & reg::ACCEL_FS_SEL_MASK) >> reg::ACCEL_FS_SEL_SHIFT;
    const double acc_lsb_per_mps2 = reg::ACCEL_LSB_PER_G_2G / static_cast<double>(1 << afs) / reg::STANDARD_GRAVITY_MPS2;
    const int gfs = (mpu_[reg::GYRO_CONFIG] & reg::GYRO_FS_SEL_MASK) >> reg::GYRO_FS_SEL_SHIFT;
    constexpr double kGyroLsbPerDps[4] = {reg::GYRO_LSB_PER_DPS_250, reg::GYRO_LSB_PER_DPS_500, reg::GYRO_LSB_PER_DPS_1000,
                                          reg::GYRO_LSB_PER_DPS_2000};
    const double gyro_lsb_per_rads = kGyroLsbPerDps[gfs] * 180.0 / std::numbers::pi;
    std::uint8_t* out = mpu_.data() + reg::ACCEL_XOUT_H;
    for (int i = 0; i < 3; ++i) {
        put_be16(out + 2 * i, saturate(latest_.acc_mps2[i] * acc_lsb_per_mps2));
        put_be16(out + 8 + 2 * i, saturate(latest_.gyro_rads[i] * gyro_lsb_per_rads));
    }
    put_be16(out + 6, 0);  // TEMP_OUT 0 = 21 degC
    mpu_[reg::INT_STATUS] |= reg::INT_STATUS_RAW_DATA_RDY_INT;
    if (mpu_[reg::INT_ENABLE] & reg::INT_ENABLE_RAW_RDY_EN) pending_edges_ = std::min(pending_edges_ + 1, kMaxQueuedEdges);
}

void Mpu9250Emulator::take_mag_measurement() {
    const std::uint8_t mode = ak_[ak8963::CNTL1] & ak8963::CNTL1_MODE_MASK;
    if (mode == ak8963::MODE_SINGLE) ak_[ak8963::CNTL1] &= static_cast<std::uint8_t>(~ak8963::CNTL1_MODE_MASK);
    if (!latest_field_uT_) return;  // the source has not given a field yet: nothing to measure
    if (ak_reading_) {
        // Data protection: a read is in progress, so this measurement is lost (DOR).
        ak_[ak8963::ST1] |= ak8963::ST1_DOR;
        return;
    }
    if (ak_[ak8963::ST1] & ak8963::ST1_DRDY) ak_[ak8963::ST1] |= ak8963::ST1_DOR;  // the previous one was never read
    const Eigen::Vector3d& b = *latest_field_uT_;
    // Body (accelerometer) axes to AK8963 axes: x_mag = y_acc, y_mag = x_acc, z_mag = -z_acc.
    const double chip[3] = {config_.source_mag_in_chip_axes ? b.x() : b.y(), config_.source_mag_in_chip_axes ? b.y() : b.x(),
                            config_.source_mag_in_chip_axes ? b.z() : -b.z()};
    const bool bit16 = ak_[ak8963::CNTL1] & ak8963::CNTL1_BIT_16;
    const double ut_per_lsb = bit16 ? ak8963::UT_PER_LSB_16BIT : ak8963::UT_PER_LSB_14BIT;
    const double max_count = bit16 ? ak8963::MAX_COUNT_16BIT : ak8963::MAX_COUNT_14BIT;
    const bool overflow = std::abs(chip[0]) + std::abs(chip[1]) + std::abs(chip[2]) >= ak8963::OVERFLOW_SUM_UT;
    for (int i = 0; i < 3; ++i) {
        // The chip's raw count is the field over the nominal sensitivity with its own axis gain
        // error; the fuse-ROM ASA is what corrects that gain.
        const double counts = chip[i] / (ut_per_lsb * ak8963::asa_factor(config_.asa[static_cast<std::size_t>(i)]));
        const double c = std::clamp(std::round(counts), -max_count, max_count);
        put_le16(ak_.data() + ak8963::HXL + 2 * i, static_cast<std::int16_t>(c));
    }
    ak_[ak8963::ST2] = static_cast<std::uint8_t>((overflow ? ak8963::ST2_HOFL : 0) | (bit16 ? ak8963::ST2_BITM : 0));
    ak_[ak8963::ST1] |= ak8963::ST1_DRDY;
    ++mag_measurements_;
}

std::error_code Mpu9250Emulator::transfer(std::uint8_t addr7, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) {
    ++transfers_;
    std::error_code ec;
    const std::uint8_t mpu_addr = config_.ad0_high ? reg::I2C_ADDRESS_AD0_HIGH : reg::I2C_ADDRESS_AD0_LOW;
    const bool ak_present = config_.magnetometer && config_.who_am_i != reg::WHO_AM_I_MPU6500;
    const bool in_reset = clock_.now() < reset_until_;
    if (nack_all_) {
        ec = make_error_code(Errc::nack);
    } else if (nack_next_ > 0) {
        --nack_next_;
        ec = make_error_code(Errc::nack);
    } else if (addr7 == mpu_addr && !in_reset) {
        advance();
        ec = mpu_transfer(tx, rx);
    } else if (addr7 == ak8963::I2C_ADDRESS && ak_present && !in_reset && bypass()) {
        advance();
        ec = ak_transfer(tx, rx);
    } else {
        ec = make_error_code(Errc::nack);  // nobody at this address (or hidden behind the MPU)
    }
    if (ec) std::fill(rx.begin(), rx.end(), std::uint8_t{0xFF});  // a released bus reads ones
    if (log_.size() < config_.log_limit) log_.push_back({addr7, std::vector<std::uint8_t>(tx.begin(), tx.end()), rx.size(), ec});
    return ec;
}

std::error_code Mpu9250Emulator::mpu_transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) {
    if (!tx.empty()) {
        mpu_ptr_ = tx[0];
        for (std::size_t i = 1; i < tx.size(); ++i) mpu_write(mpu_ptr_++, tx[i]);
        if (tx.size() > 1 && !rx.empty()) mpu_ptr_ = tx[0];  // unusual, but keep reads at the named register
    }
    for (auto& b : rx) b = mpu_read(mpu_ptr_++);
    mpu_ptr_ &= 0x7F;
    return {};
}

std::error_code Mpu9250Emulator::ak_transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) {
    if (!tx.empty()) {
        ak_ptr_ = tx[0];
        for (std::size_t i = 1; i < tx.size(); ++i) ak_write(ak_ptr_++, tx[i]);
    }
    for (auto& b : rx) b = ak_read(ak_ptr_++);
    return {};
}

std::uint8_t Mpu9250Emulator::mpu_read(std::uint8_t r) {
    r &= 0x7F;
    if (r == reg::WHO_AM_I) return config_.who_am_i;
    const std::uint8_t v = mpu_[r];
    if (r == reg::INT_STATUS) mpu_[r] = 0;  // cleared by the read
    return v;
}

void Mpu9250Emulator::mpu_write(std::uint8_t r, std::uint8_t v) {
    r &= 0x7F;
    if (is_read_only(r)) return;
    if (r == reg::PWR_MGMT_1 && (v & reg::PWR_MGMT_1_H_RESET)) {
        // Every register back to its reset value; the part answers again after its start-up
        // time. The AK8963 is a separate die and keeps its state, but bypass is off again.
        reset_mpu();
        reset_until_ = clock_.now() + std::chrono::milliseconds(reg::RESET_WAIT_MS);
        restart_schedule(reset_until_);
        return;
    }
    const bool was_awake = awake();
    mpu_[r] = v;
    if (r == reg::SMPLRT_DIV || (r == reg::PWR_MGMT_1 && !was_awake && awake())) restart_schedule(clock_.now());
}

std::uint8_t Mpu9250Emulator::ak_read(std::uint8_t r) {
    r &= 0x1F;
    const std::uint8_t mode = ak_[ak8963::CNTL1] & ak8963::CNTL1_MODE_MASK;
    switch (r) {
        case ak8963::WIA: return ak8963::WIA_VALUE;
        case ak8963::ST1: {
            const std::uint8_t v = ak_[r];
            if (v & ak8963::ST1_DRDY) ak_reading_ = true;
            return v;
        }
        case ak8963::ST2: {
            const std::uint8_t v = ak_[r];
            ak_[ak8963::ST1] &= static_cast<std::uint8_t>(~(ak8963::ST1_DRDY | ak8963::ST1_DOR));
            ak_reading_ = false;
            return v;
        }
        case ak8963::ASAX:
        case ak8963::ASAY:
        case ak8963::ASAZ:
            return mode == ak8963::MODE_FUSE_ROM ? config_.asa[static_cast<std::size_t>(r - ak8963::ASAX)] : 0x00;
        default:
            if (r >= ak8963::HXL && r <= ak8963::HZH) {
                // Reading the data starts the protected read (until ST2) and, like reading ST2,
                // returns DRDY and DOR to 0.
                if (ak_[ak8963::ST1] & ak8963::ST1_DRDY) ak_reading_ = true;
                ak_[ak8963::ST1] &= static_cast<std::uint8_t>(~(ak8963::ST1_DRDY | ak8963::ST1_DOR));
            }
            return ak_[r];
    }
}

void Mpu9250Emulator::ak_write(std::uint8_t r, std::uint8_t v) {
    r &= 0x1F;
    switch (r) {
        case ak8963::CNTL1: {
            ak_[r] = v;
            mag_origin_ = clock_.now();
            mag_taken_ = 0;
            return;
        }
        case ak8963::CNTL2:
            if (v & ak8963::CNTL2_SRST) reset_ak();
            return;
        case ak8963::ASTC:
        case ak8963::I2CDIS: ak_[r] = v; return;
        default: return;  // read-only
    }
}

}  // namespace reckon::hw
