// The driver over the emulator fed by the simulator: the end-to-end path the demo uses.
#include "common/hw/mpu9250/mpu9250_driver.hpp"
#include "common/hw/mpu9250/mpu9250_emulator.hpp"
#include "common/sim/simulated_imu.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

namespace reckon::hw {
namespace {

ImuSample run_and_compare(sim::MagAxes axes, double& turned_rad, double& worst_mag_uT, int& with_mag) {
    sim::GroundPath path({0, 0}, 0.0);
    path.still(0.5).turn_by(std::numbers::pi / 2, 2.0).still(0.5);
    sim::ImuErrorModel model = sim::ImuErrorModel::ideal();
    model.mag_axes = axes;
    sim::SimulatedImu simu(path, model, 100.0, 7);
    sim::ImuErrorModel body_model = model;
    body_model.mag_axes = sim::MagAxes::body;
    sim::SimulatedImu reference(path, body_model, 100.0, 7);  // the same samples, in body axes

    ManualClock clock;
    std::vector<ImuSample> served;
    Mpu9250EmulatorConfig ec;
    ec.source_mag_in_chip_axes = axes == sim::MagAxes::chip;
    Mpu9250Emulator emu(clock, [&] {
        served.push_back(reference.next());
        return simu.next();
    }, ec);
    Mpu9250Config cfg;
    cfg.sample_rate_hz = 100;
    cfg.data_ready = sim::MagAxes::chip == axes ? DataReadyMode::interrupt : DataReadyMode::poll;
    cfg.int_line = &emu.int_line();
    Mpu9250 imu(emu, clock, cfg);
    EXPECT_FALSE(imu.init()) << imu.status().last_error;
    turned_rad = 0;
    worst_mag_uT = 0;
    with_mag = 0;
    ImuSample s;
    for (int i = 0; i < 300; ++i) {
        EXPECT_FALSE(imu.read(s)) << imu.status().last_error;
        turned_rad += s.gyro_rads.z() * 0.01;
        // The AK8963's 100 Hz runs from its own mode write, 0.3 ms after the MPU's sample
        // times: the field read now was measured from this sample (when the driver polled a
        // little after the sample time) or from the one before (woken at the edge itself).
        if (s.mag_uT && served.size() >= 2 && served.back().mag_uT && served[served.size() - 2].mag_uT) {
            ++with_mag;
            const double e_last = (*s.mag_uT - *served.back().mag_uT).cwiseAbs().maxCoeff();
            const double e_prev = (*s.mag_uT - *served[served.size() - 2].mag_uT).cwiseAbs().maxCoeff();
            worst_mag_uT = std::max(worst_mag_uT, std::min(e_last, e_prev));
        }
    }
    return s;
}

TEST(Mpu9250Sim, ATurnAboutBodyZShowsOnGyroZAndTheFieldComesThrough) {
    for (const auto axes : {sim::MagAxes::body, sim::MagAxes::chip}) {
        double turned = 0, worst = 0;
        int with_mag = 0;
        const ImuSample last = run_and_compare(axes, turned, worst, with_mag);
        EXPECT_NEAR(turned, std::numbers::pi / 2, 0.01);
        EXPECT_NEAR(last.acc_mps2.z(), 9.80665, 0.01);
        EXPECT_NEAR(last.gyro_rads.norm(), 0.0, 0.002);
        EXPECT_GT(with_mag, 250);
        // The field read back is the simulated body field within half a count of the AK8963
        // (0.15 uT times the largest ASA factor here, 1.203).
        EXPECT_LT(worst, 0.5 * 0.15 * 1.21);
    }
}

}  // namespace
}  // namespace reckon::hw
