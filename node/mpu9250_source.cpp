#include "node/mpu9250_source.hpp"

#include "common/hw/hw_error.hpp"
#include "common/hw/linux/linux_gpio_line.hpp"
#include "common/hw/linux/linux_i2c_bus.hpp"
#include "common/sim/experiments.hpp"
#include "common/sim/simulated_imu.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace reckon::node {

bool mpu9250_rate_supported(double rate_hz) {
    if (!(rate_hz > 0.0)) return false;
    const double n = 1000.0 / rate_hz;
    return std::abs(n - std::round(n)) < 1e-9 && n >= 1.0 && n <= 256.0;
}

std::optional<SimMagDisturbance> parse_sim_mag_disturbance(std::string_view text) {
    double v[3] = {0.0, 0.0, SimMagDisturbance{}.field_uT};
    int n = 0;
    const char* p = text.data();
    const char* const end = text.data() + text.size();
    while (n < 3) {
        const auto [next, ec] = std::from_chars(p, end, v[n]);
        if (ec != std::errc{} || !std::isfinite(v[n])) return std::nullopt;
        ++n;
        p = next;
        if (p == end) break;
        if (*p != ',') return std::nullopt;
        ++p;
    }
    if (p != end || n < 2) return std::nullopt;
    if (!(v[0] >= 0.0 && v[1] > v[0] && std::abs(v[2]) <= 4900.0)) return std::nullopt;
    return SimMagDisturbance{v[0], v[1], v[2]};
}

namespace {

// The simulated run the emulator serves: a ground experiment (the node pushed round it, for ever
// for the closed shapes) or a calibration motion.
std::shared_ptr<sim::SimulatedImu> simulated_run(const std::string& name, double rate_hz, std::uint64_t seed) {
    if (auto path = sim::experiment_path(name)) {
        return std::make_shared<sim::SimulatedImu>(std::move(*path), sim::ImuErrorModel{}, rate_hz, seed);
    }
    if (auto e = sim::make_experiment(name)) {
        return std::make_shared<sim::SimulatedImu>(e->trajectory, sim::ImuErrorModel{}, rate_hz, seed);
    }
    throw std::runtime_error("--imu: unknown experiment '" + name + "'");
}

}  // namespace

Mpu9250Source::Mpu9250Source(const ImuSetup& setup) {
    if (!mpu9250_rate_supported(setup.rate_hz)) {
        throw std::runtime_error("--rate " + std::to_string(setup.rate_hz) +
                                 " Hz: the MPU-9250 makes 1000/N Hz only (20, 25, 50, 100, 125, 200, 250, 500, 1000, ...)");
    }
    hw::Mpu9250Config config;
    config.sample_rate_hz = setup.rate_hz;
    config.use_magnetometer = setup.use_magnetometer;
    // The DLPF well below Nyquist at every rate, and wide enough for a board's turns.
    config.dlpf_bandwidth_hz = setup.rate_hz >= 400 ? 184 : setup.rate_hz >= 200 ? 92 : setup.rate_hz >= 100 ? 41 : 10;
    if (setup.imu.rfind(kSimulatedImuPrefix, 0) == 0) {
        if (setup.fast) {
            clock_ = std::make_unique<hw::ManualClock>();
        } else {
            clock_ = std::make_unique<hw::SteadyClock>();
        }
        auto run = simulated_run(setup.imu.substr(kSimulatedImuPrefix.size()), setup.rate_hz, setup.seed);
        if (setup.mag_disturbance) {
            // Time from the sample count: the simulator's own clock restarts on a closed course.
            const SimMagDisturbance d = *setup.mag_disturbance;
            const double rate_hz = setup.rate_hz;
            emulator_ = std::make_unique<hw::Mpu9250Emulator>(*clock_, [run, d, rate_hz, n = std::uint64_t{0}]() mutable {
                ImuSample s = run->next();
                const double t_s = static_cast<double>(n++) / rate_hz;
                if (s.mag_uT && t_s >= d.start_s && t_s < d.end_s) s.mag_uT->x() += d.field_uT;
                return s;
            });
        } else {
            emulator_ = std::make_unique<hw::Mpu9250Emulator>(*clock_, [run] { return run->next(); });
        }
        // On a manual clock only the INT line moves time on (each wait advances to the next
        // sample); in real time polling is what a board without the INT wire does.
        if (setup.fast || setup.int_line >= 0) {
            config.data_ready = hw::DataReadyMode::interrupt;
            config.int_line = &emulator_->int_line();
        }
        driver_ = std::make_unique<hw::Mpu9250>(*emulator_, *clock_, config);
    } else if (setup.imu == "mpu9250") {
        clock_ = std::make_unique<hw::SteadyClock>();
        auto bus = std::make_unique<hw::LinuxI2cBus>(setup.i2c);
        if (bus->open()) {
            throw std::runtime_error("IMU: " + bus->error_text() + " (is I2C enabled? on a Raspberry Pi: dtparam=i2c_arm=on)");
        }
        bus_ = std::move(bus);
        if (setup.int_line >= 0) {
            try {
                int_line_ = std::make_unique<hw::LinuxGpioLine>(hw::LinuxGpioLine::input(
                    {setup.gpiochip, std::to_string(setup.int_line), "reckon-imu-int"}, hw::Edge::rising));
            } catch (const std::exception& e) {
                throw std::runtime_error(std::string("IMU INT line: ") + e.what());
            }
            config.data_ready = hw::DataReadyMode::interrupt;
            config.int_line = int_line_.get();
        }
        driver_ = std::make_unique<hw::Mpu9250>(*bus_, *clock_, config);
    } else {
        throw std::runtime_error("--imu must be sim:<experiment> or mpu9250, got '" + setup.imu + "'");
    }
    if (const auto ec = driver_->init()) {
        const std::string why = driver_->status().last_error.empty() ? ec.message() : driver_->status().last_error;
        throw std::runtime_error("IMU: " + why);
    }
}

Mpu9250Source::~Mpu9250Source() = default;

std::error_code Mpu9250Source::read(ImuSample& out) {
    if (const auto ec = driver_->read(out)) return ec;
    // Sample times count from the first sample, whatever the clock's epoch.
    const auto t = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(out.t_s));
    if (t0_.count() < 0) t0_ = t;
    out.t_s = std::chrono::duration<double>(t - t0_).count();
    return {};
}

nlohmann::json Mpu9250Source::status() const {
    const hw::Mpu9250Status& s = driver_->status();
    return {
        {"device", driver_->describe()},
        {"samples", s.samples},
        {"mag_samples", s.mag_samples},
        {"read_errors", s.read_errors},
        {"retries", s.retries},
        {"mag_overflows", s.mag_overflows},
        {"data_ready_timeouts", s.data_ready_timeouts},
        {"saturated_samples", s.saturated_samples},
        {"consecutive_failures", s.consecutive_failures},
        {"last_error", s.last_error},
    };
}

}  // namespace reckon::node
