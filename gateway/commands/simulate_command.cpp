#include "gateway/commands/simulate_command.hpp"
#include "gateway/commands/flag_text.hpp"
#include "gateway/analysis/partial_file.hpp"

#include "common/sim/experiments.hpp"
#include "common/sim/magnetic_environment.hpp"
#include "common/sim/simulated_imu.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <vector>

namespace reckon::gateway {
namespace {

/// One output file: a PartialFile written through a large buffer (std::to_chars, one
/// fwrite per megabyte: a 1000 Hz run is hundreds of thousands of rows), renamed over `path`
/// by commit(). Destroyed without commit(), it removes the partial file: a failed run leaves
/// any previous output as it was, never a half-written file.
class AtomicOutput {
public:
    AtomicOutput(std::filesystem::path path, const char* flag) : partial_(std::move(path), flag) {
        buffer_.reserve(kFlushAt + 1024);
    }

    void text(std::string_view s) {
        buffer_.insert(buffer_.end(), s.begin(), s.end());
        maybe_flush();
    }
    void put(char c) { buffer_.push_back(c); }
    /// A number in at most `digits` significant digits (0: the shortest that reads back exactly).
    void number(double v, int digits) {
        char tmp[64];
        const auto r = digits > 0 ? std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::general, digits)
                                  : std::to_chars(tmp, tmp + sizeof tmp, v);
        buffer_.insert(buffer_.end(), tmp, r.ptr);
    }
    void end_row() {
        buffer_.push_back('\n');
        maybe_flush();
    }

    /// Flushes and closes the partial file (throws naming the flag when the disk refused).
    void close() {
        flush();
        partial_.close();
    }
    void commit() { partial_.commit(); }

private:
    static constexpr std::size_t kFlushAt = 1 << 20;
    void maybe_flush() {
        if (buffer_.size() >= kFlushAt) flush();
    }
    void flush() {
        // A short write shows as an error of the stream, which close() reports.
        if (!buffer_.empty()) std::fwrite(buffer_.data(), 1, buffer_.size(), partial_.file());
        buffer_.clear();
    }

    PartialFile partial_;
    std::vector<char> buffer_;
};

// Sensor values keep 9 significant digits: enough to give back the exact ADC count of every
// range (at most 5 digits of counts) and 1e-9 of an ideal reading.
constexpr int kDigits = 9;

void write_shape(AtomicOutput& out, const sim::Experiment& e) {
    out.text("{\"vertices\": [");
    for (std::size_t i = 0; i < e.vertices_m.size(); ++i) {
        if (i) out.text(", ");
        out.put('[');
        out.number(e.vertices_m[i].x() == 0.0 ? 0.0 : e.vertices_m[i].x(), 0);  // no "-0"
        out.text(", ");
        out.number(e.vertices_m[i].y() == 0.0 ? 0.0 : e.vertices_m[i].y(), 0);
        out.put(']');
    }
    out.text("], \"length_m\": ");
    out.number(e.length_m, 0);
    out.text("}");
    out.end_row();
}

std::filesystem::path normalised(const std::string& p) {
    std::error_code ec;
    auto abs = std::filesystem::absolute(p, ec);
    return (ec ? std::filesystem::path(p) : abs).lexically_normal();
}

void print_experiments(std::ostream& out) {
    out << "experiment     kind          length_m  duration_s  vertices\n";
    for (const auto& name : sim::all_experiment_names()) {
        const auto e = sim::make_experiment(name);
        char line[160];
        std::snprintf(line, sizeof line, "%-14s %-12s %9.1f %11.1f  %zu\n", name.c_str(),
                      e->kind == sim::ExperimentKind::calibration ? "calibration" : "ground path", e->length_m,
                      e->trajectory->duration_s(), e->vertices_m.size());
        out << line;
    }
    out << "line-L, triangle-L and square-L take any side L in metres (0 < L <= 10000)\n";
}

}  // namespace

SimulateCommand::SimulateCommand(CLI::App& app)
    : sub_(app.add_subcommand("simulate", "write a simulated MPU-9250 recording of a thesis experiment")) {
    sub_->add_flag("--list", list_, "list the experiments with their lengths and durations, and exit");
    sub_->add_option("--experiment", experiment_,
                     "line-L, triangle-L, square-L (L in m), spiral, squares, calib-accel, calib-mag (see --list)");
    sub_->add_option("--seed", seed_, "unit and noise seed, 0..2^64-1 (default 1): the same seed, the same unit");
    sub_->add_option("--rate", rate_, "sample rate in Hz, 20-1000 (default 20, as in the thesis)");
    sub_->add_option("--errors", errors_, "error model: datasheet (raw unit, default), calibrated, ideal");
    sub_->add_option("--gyro-range", gyro_range_, "gyro full scale in deg/s: 250 (default), 500, 1000, 2000");
    sub_->add_option("--accel-range", accel_range_, "accelerometer full scale in g: 2 (default), 4, 8, 16");
    sub_->add_option("--mag-rate", mag_rate_, "AK8963 continuous mode: 100 Hz (default) or 8 Hz");
    sub_->add_option("--mag-env", mag_env_,
                     "magnetic surroundings: none (default: the earth's field alone), floor (steel under and beside the "
                     "course, next to a stop) or scooter (floor plus an e-scooter's motor current); see docs/simulation.md");
    sub_->add_option("--output", output_, "IMU CSV t,gx,gy,gz,ax,ay,az,mx,my,mz (s, rad/s, m/s^2, uT; body frame)");
    sub_->add_option("--truth", truth_, "true trajectory CSV t,x,y,z,qw,qx,qy,qz (ENU m from the start, body to ENU)");
    sub_->add_option("--truth-shape", shape_, "ground-truth shape JSON {\"vertices\": [[x, y], ...], \"length_m\": L}");
}

int SimulateCommand::run() {
    if (list_) {
        print_experiments(std::cout);
        return 0;
    }
    std::optional<sim::Experiment> experiment;
    sim::ImuErrorModel model;
    double rate_hz = 0.0;
    std::uint64_t seed = 0;
    sim::MagEnvironmentKind mag_env = sim::MagEnvironmentKind::none;
    try {
        if (experiment_.empty()) throw UsageError("--experiment is required (or --list)");
        experiment = sim::make_experiment(experiment_);
        if (!experiment) {
            throw UsageError("--experiment: unknown experiment '" + experiment_ + "' (known: " +
                             joined(sim::all_experiment_names()) + "; line-L, triangle-L, square-L take any side L in m)");
        }
        if (output_.empty()) throw UsageError("--output is required");
        const auto r = parse_number<double>(rate_);
        if (!r || !(*r >= 20.0 && *r <= 1000.0)) throw UsageError("--rate must be 20..1000 Hz, got '" + rate_ + "'");
        rate_hz = *r;
        const auto s = parse_number<std::uint64_t>(seed_);
        if (!s) throw UsageError("--seed must be a whole number 0..18446744073709551615, got '" + seed_ + "'");
        seed = *s;
        const auto m = sim::ImuErrorModel::preset(errors_);
        if (!m) throw UsageError("--errors: unknown error model '" + errors_ + "' (known: " + joined(sim::ImuErrorModel::preset_names()) + ")");
        model = *m;
        const auto gr = parse_number<int>(gyro_range_);
        const auto gyro_range = gr ? sim::gyro_range_of_dps(*gr) : std::nullopt;
        if (!gyro_range) throw UsageError("--gyro-range must be 250, 500, 1000 or 2000 (deg/s), got '" + gyro_range_ + "'");
        model.gyro_range = *gyro_range;
        const auto ar = parse_number<int>(accel_range_);
        const auto accel_range = ar ? sim::accel_range_of_g(*ar) : std::nullopt;
        if (!accel_range) throw UsageError("--accel-range must be 2, 4, 8 or 16 (g), got '" + accel_range_ + "'");
        model.acc_range = *accel_range;
        const auto mr = parse_number<int>(mag_rate_);
        if (!mr || (*mr != 8 && *mr != 100)) throw UsageError("--mag-rate must be 8 or 100 (Hz), got '" + mag_rate_ + "'");
        model.mag_rate_hz = *mr;
        const auto env = sim::parse_mag_environment(mag_env_);
        if (!env) throw UsageError("--mag-env: unknown environment '" + mag_env_ + "' (known: " + joined(sim::mag_environment_names()) + ")");
        mag_env = *env;

        // Three different files: writing one over another would lose it.
        struct Named {
            const std::string* path;
            const char* flag;
        };
        const Named files[] = {{&output_, "--output"}, {&truth_, "--truth"}, {&shape_, "--truth-shape"}};
        for (std::size_t i = 0; i < std::size(files); ++i) {
            for (std::size_t j = i + 1; j < std::size(files); ++j) {
                if (files[i].path->empty() || files[j].path->empty()) continue;
                if (normalised(*files[i].path) == normalised(*files[j].path)) {
                    throw UsageError(std::string(files[j].flag) + " must not be the " + files[i].flag + " file");
                }
            }
        }
    } catch (const UsageError& e) {
        std::cerr << "reckon-gateway simulate: " << e.what() << "\n";
        return 2;
    }

    try {
        sim::SimulatedImu imu(experiment->trajectory, model, rate_hz, seed);
        if (mag_env != sim::MagEnvironmentKind::none) {
            imu.set_magnetic_environment(std::make_shared<const sim::MagneticEnvironment>(
                sim::MagneticEnvironment::make(mag_env, experiment->vertices_m, model.mag_field_enu_uT, seed)));
        }
        std::optional<AtomicOutput> run, truth, shape;
        run.emplace(output_, "--output");
        if (!truth_.empty()) truth.emplace(truth_, "--truth");
        if (!shape_.empty()) shape.emplace(shape_, "--truth-shape");

        // One pass: from t = 0 to the end of the trajectory, both included.
        const double duration = experiment->trajectory->duration_s();
        const auto last = static_cast<std::int64_t>(std::floor(duration * rate_hz + 1e-9));
        run->text("t,gx,gy,gz,ax,ay,az,mx,my,mz\n");
        if (truth) truth->text("t,x,y,z,qw,qx,qy,qz\n");
        std::int64_t with_mag = 0;
        for (std::int64_t k = 0; k <= last; ++k) {
            const ImuSample s = imu.next();
            run->number(s.t_s, 0);
            for (const Eigen::Vector3d* v : {&s.gyro_rads, &s.acc_mps2}) {
                for (int i = 0; i < 3; ++i) {
                    run->put(',');
                    run->number((*v)[i], kDigits);
                }
            }
            if (s.mag_uT) {
                ++with_mag;
                for (int i = 0; i < 3; ++i) {
                    run->put(',');
                    run->number((*s.mag_uT)[i], kDigits);
                }
            } else {
                run->text(",,,");
            }
            run->end_row();
            if (truth) {
                const sim::TruePose& p = imu.truth();
                truth->number(s.t_s, 0);
                for (int i = 0; i < 3; ++i) {
                    truth->put(',');
                    truth->number(p.pos_m[i], kDigits);
                }
                const Eigen::Quaterniond q = p.q_body_to_enu.normalized();
                for (const double c : {q.w(), q.x(), q.y(), q.z()}) {
                    truth->put(',');
                    truth->number(c, kDigits);
                }
                truth->end_row();
            }
        }
        if (shape) write_shape(*shape, *experiment);

        // Every file complete before any replaces its destination.
        run->close();
        if (truth) truth->close();
        if (shape) shape->close();
        run->commit();
        if (truth) truth->commit();
        if (shape) shape->commit();
        std::cout << "simulate: " << experiment->name << ", " << (last + 1) << " samples (" << with_mag
                  << " with a magnetometer reading) over " << duration << " s at " << rate_hz << " Hz, errors "
                  << errors_ << ", seed " << seed
                  << (mag_env == sim::MagEnvironmentKind::none ? std::string() : ", mag-env " + mag_env_) << " -> " << output_
                  << "\n";
    } catch (const std::exception& e) {
        std::cerr << "reckon-gateway simulate: " << e.what() << "\n";
        return 1;
    }
    return 0;
}

}  // namespace reckon::gateway
