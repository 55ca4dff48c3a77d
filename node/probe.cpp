#include "node/probe.hpp"

#include <cstdio>
#include <iostream>
#include <thread>

namespace reckon::node {
namespace {

std::string vector_text(const Eigen::Vector3d& v, const char* fmt) {
    char buf[96];
    std::snprintf(buf, sizeof buf, fmt, v.x(), v.y(), v.z());
    return buf;
}

bool probe_imu(const ProbeOptions& o, std::ostream& out, std::ostream& err) {
    try {
        Mpu9250Source imu(o.imu);
        out << "IMU: " << imu.describe() << "\n";
        const hw::Mpu9250Identity& id = imu.driver().identity();
        if (!id.note.empty()) out << "  note: " << id.note << "\n";
        for (int i = 0; i < o.samples; ++i) {
            ImuSample s;
            if (const auto ec = imu.read(s)) {
                const std::string why = imu.driver().status().last_error;
                err << "reckon-node probe: IMU: no sample: " << (why.empty() ? ec.message() : why) << "\n";
                return false;
            }
            out << "  sample " << i + 1 << ": gyro " << vector_text(s.gyro_rads, "%8.4f %8.4f %8.4f") << " rad/s  acc "
                << vector_text(s.acc_mps2, "%7.3f %7.3f %7.3f") << " m/s^2  mag "
                << (s.mag_uT ? vector_text(*s.mag_uT, "%7.2f %7.2f %7.2f") + " uT" : std::string("(no fresh reading)"))
                << "\n";
        }
        return true;
    } catch (const std::exception& e) {
        err << "reckon-node probe: " << e.what() << "\n";
        return false;
    }
}

bool probe_radio(const ProbeOptions& o, std::ostream& out, std::ostream& err) {
    try {
        hw::LoraRadio radio(o.radio);
        char version[8];
        std::snprintf(version, sizeof version, "0x%02X", radio.driver().version());
        out << "radio: " << radio.describe() << ", RegVersion " << version << "\n";
        hw::Sx127x& d = radio.driver();
        if (const auto ec = d.start_receive()) {
            err << "reckon-node probe: radio: cannot enter receive: " << d.last_error() << "\n";
            return false;
        }
        // RegRssiValue settles within a few symbols of entering RX.
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        double rssi_dbm = 0.0;
        if (const auto ec = d.current_rssi_dbm(rssi_dbm)) {
            err << "reckon-node probe: radio: cannot read RSSI: " << d.last_error() << "\n";
            return false;
        }
        char line[64];
        std::snprintf(line, sizeof line, "  noise floor RSSI: %.1f dBm\n", rssi_dbm);
        out << line;
        (void)d.standby();
        return true;
    } catch (const std::exception& e) {
        err << "reckon-node probe: " << e.what() << "\n";
        return false;
    }
}

}  // namespace

int run_probe(const ProbeOptions& o, std::ostream& out, std::ostream& err) {
    const bool imu_ok = probe_imu(o, out, err);
    const bool radio_ok = probe_radio(o, out, err);
    return imu_ok && radio_ok ? 0 : 1;
}

}  // namespace reckon::node
