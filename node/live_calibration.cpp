#include "node/live_calibration.hpp"

#include "common/calib/calibration_error.hpp"
#include "common/calib/calibration_json.hpp"
#include "common/sim/experiments.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace reckon::node {
namespace {

struct Failure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

bool emulated(const ImuSetup& s) { return s.imu.rfind(kSimulatedImuPrefix, 0) == 0; }

// How long the emulated unit's motion lasts (calibration motions have a fixed length).
double motion_duration_s(const std::string& imu) {
    const auto e = sim::make_experiment(std::string_view(imu).substr(kSimulatedImuPrefix.size()));
    return e && e->kind == sim::ExperimentKind::calibration ? e->trajectory->duration_s() : 0.0;
}

Calibration read_base(const std::filesystem::path& file, const std::string& flag) {
    std::ifstream in(file);
    if (!in) throw Failure(flag + " " + file.string() + ": cannot be read");
    std::stringstream text;
    text << in.rdbuf();
    Calibration c;
    try {
        from_json(nlohmann::json::parse(text.str()), c);
    } catch (const std::exception& e) {
        throw Failure(flag + " " + file.string() + " is not a calibration file (" + e.what() +
                      "); pass --merge with a good one, or remove it");
    }
    return c;
}

void write_atomically(const std::filesystem::path& file, const std::string& text) {
    const std::filesystem::path tmp = file.string() + ".partial";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw Failure("--output " + file.string() + ": cannot create " + tmp.string());
        f << text;
        f.flush();
        if (!f) {
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            throw Failure("--output " + file.string() + ": could not write " + tmp.string() + " (disk full?)");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, file, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw Failure("--output " + file.string() + ": cannot replace it: " + ec.message());
    }
}

// Reads samples from the driver for `seconds` of sensor time.
void record(Mpu9250Source& imu, double seconds, std::vector<ImuSample>& into) {
    std::optional<double> start;
    int failures = 0;
    for (;;) {
        ImuSample s;
        if (const auto ec = imu.read(s)) {
            // A few misses are noise on a real bus; a run of them is a sensor that stopped.
            if (++failures >= 10) {
                const std::string why = imu.driver().status().last_error;
                throw Failure("the IMU stopped answering: " + (why.empty() ? ec.message() : why));
            }
            continue;
        }
        failures = 0;
        if (!start) start = s.t_s;
        if (s.t_s - *start >= seconds) return;
        into.push_back(s);
    }
}

void wait_for_enter(std::istream& in, std::ostream& out, const std::string& prompt) {
    out << prompt << " -- press Enter when ready" << std::endl;
    std::string line;
    if (!std::getline(in, line)) throw Failure("no answer on standard input (run calibrate on a terminal, or pass --no-prompt)");
}

// The orientations asked for, in the order of the simulated sequence: each face up, then (for
// the ellipsoid fit) tilted between them.
std::vector<std::string> accel_poses(const std::string& method) {
    std::vector<std::string> poses = {"z axis up (lying flat, face up)", "x axis up", "y axis up",
                                      "z axis down (face down)", "x axis down", "y axis down"};
    if (method == "single-position") return {"lying level, z axis up"};
    if (method == "ellipsoid") {
        for (const char* corner : {"+x +y +z", "-x +y +z", "+x -y +z", "-x -y +z", "+x +y -z", "-x +y -z", "+x -y -z", "-x -y -z"}) {
            poses.push_back(std::string("tilted with the corner ") + corner + " up");
        }
    }
    return poses;
}

}  // namespace

int run_live_calibration(const LiveCalibrationOptions& o, std::istream& in, std::ostream& out, std::ostream& err) {
    const char* prog = "reckon-node calibrate: ";
    const auto method = resolve_calibration_method(o.part, o.method);
    if (!method) {
        err << prog << "--method '" << o.method << "' for --" << part_name(o.part) << ": use "
            << calibration_method_list(o.part) << "\n";
        return 2;
    }
    if (o.output.empty()) {
        err << prog << "--output is required\n";
        return 2;
    }
    if (o.duration_s < 0.0 || !std::isfinite(o.duration_s)) {
        err << prog << "--duration must be a positive number of seconds\n";
        return 2;
    }
    try {
        // The base first, so that a bad file is reported before any recording.
        Calibration cal;
        std::string kept;
        if (!o.merge.empty()) {
            cal = read_base(o.merge, "--merge");
            kept = o.merge.string();
        } else if (std::filesystem::exists(o.output)) {
            cal = read_base(o.output, "--output");
            kept = o.output.string();
        }

        ImuSetup setup = o.imu;
        const bool is_emulated = emulated(setup);
        setup.fast = is_emulated;  // the emulated unit plays its motion as fast as we read it
        std::unique_ptr<Mpu9250Source> imu;
        try {
            imu = std::make_unique<Mpu9250Source>(setup);
        } catch (const std::exception& e) {
            throw Failure(e.what());
        }
        out << "IMU: " << imu->describe() << "\n";

        std::vector<ImuSample> samples;
        const double motion_s = is_emulated ? motion_duration_s(setup.imu) : 0.0;
        const bool ask = o.prompt && !is_emulated;
        switch (o.part) {
            case CalibrationPart::gyro: {
                const double d = o.duration_s > 0 ? o.duration_s : (motion_s > 0 ? motion_s : 10.0);
                if (ask) wait_for_enter(in, out, "Put the sensor down and keep it still for " + std::to_string(int(d)) + " s");
                record(*imu, d, samples);
                break;
            }
            case CalibrationPart::accel: {
                if (is_emulated) {
                    const double d = o.duration_s > 0 ? o.duration_s : (motion_s > 0 ? motion_s : 10.0);
                    out << "emulated: recording " << d << " s of " << setup.imu << "\n";
                    record(*imu, d, samples);
                } else if (*method == "dance") {
                    // The magnetometer's figure-eight, not still poses: one recording.
                    const double d = o.duration_s > 0 ? o.duration_s : 60.0;
                    if (ask) {
                        wait_for_enter(in, out, "Hold the sensor still for 3 s, then turn it slowly in figure-eights "
                                                "through every orientation, without moving the hand about, for " +
                                                    std::to_string(int(d)) + " s in all");
                    }
                    record(*imu, d, samples);
                } else {
                    const double d = o.duration_s > 0 ? o.duration_s : 4.0;
                    const auto poses = accel_poses(*method);
                    for (std::size_t k = 0; k < poses.size(); ++k) {
                        if (ask) {
                            wait_for_enter(in, out, "Orientation " + std::to_string(k + 1) + " of " +
                                                        std::to_string(poses.size()) + ": hold the sensor still with " + poses[k]);
                        }
                        record(*imu, d, samples);
                    }
                }
                break;
            }
            case CalibrationPart::mag: {
                const double d = o.duration_s > 0 ? o.duration_s : (motion_s > 0 ? motion_s : 30.0);
                if (ask) {
                    wait_for_enter(in, out, "Move the sensor in slow figure-eights through every orientation for " +
                                                std::to_string(int(d)) + " s, away from metal and magnets");
                }
                record(*imu, d, samples);
                break;
            }
        }
        out << "recorded " << samples.size() << " samples\n";
        const std::string source = is_emulated ? setup.imu : imu->describe();
        try {
            out << calibrate_part(o.part, *method, samples, source, cal);
        } catch (const CalibrationRefused& e) {
            err << prog << "refused: " << e.what() << "\n";
            return 1;
        }
        nlohmann::json j;
        to_json(j, cal);
        write_atomically(o.output, j.dump(2) + "\n");
        out << "wrote " << o.output.string() << " (" << calibration_parts(cal) << ")";
        if (!kept.empty()) out << "; kept the other parts of " << kept;
        out << "\n";
        return 0;
    } catch (const Failure& e) {
        err << prog << e.what() << "\n";
        return 1;
    }
}

}  // namespace reckon::node
