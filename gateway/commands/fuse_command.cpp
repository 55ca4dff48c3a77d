#include "gateway/commands/fuse_command.hpp"

#include "common/data/imu_csv.hpp"
#include "common/eval/orientation_error.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/fuse_run.hpp"
#include "gateway/analysis/partial_file.hpp"
#include "gateway/analysis/quaternion_csv.hpp"
#include "gateway/analysis/text_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace reckon::gateway {
namespace {

std::string sensors_of(const EstimatorInfo& info) {
    std::string s = info.gyro == SensorUse::required ? "gyro" : "";
    if (info.name != "angular-rate") s += s.empty() ? "acc" : " acc";
    if (info.magnetometer == SensorUse::required) s += " mag";
    if (info.magnetometer == SensorUse::optional) s += " [mag]";
    return s;
}

void print_algorithms(std::ostream& out) {
    out << "algorithm      kind       sensors          parameters (default [IMU-only default] unit: meaning)\n";
    for (const EstimatorInfo& info : estimator_registry()) {
        out << std::left << std::setw(15) << info.name << std::setw(11) << (info.recursive ? "recursive" : "static")
            << std::setw(17) << sensors_of(info);
        if (info.params.empty()) out << "-";
        bool first = true;
        for (const ParamSpec& p : info.params) {
            if (!first) out << "\n" << std::string(43, ' ');
            first = false;
            out << p.key << "=" << p.default_marg;
            if (p.default_imu != p.default_marg && info.has_imu_variant()) out << " [" << p.default_imu << "]";
            out << " " << p.unit << ": " << p.description;
        }
        out << "\n           " << info.citation << "\n";
    }
    out << "[mag] = optional: --no-mag runs the IMU-only variant\n";
}

// "key=value" or "algorithm.key=value" -> (algorithm or "", key, value).
struct ParamArg {
    std::string algorithm, key;
    double value;
};

ParamArg parse_param(const std::string& text) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) throw UsageError("--param '" + text + "': expected key=value");
    std::string key = text.substr(0, eq);
    const std::string value_text = text.substr(eq + 1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(value_text.data(), value_text.data() + value_text.size(), value);
    if (value_text.empty() || ec != std::errc{} || end != value_text.data() + value_text.size() || !std::isfinite(value)) {
        throw UsageError("--param '" + text + "': '" + value_text + "' is not a number");
    }
    std::string algorithm;
    if (const auto dot = key.find('.'); dot != std::string::npos) {
        algorithm = key.substr(0, dot);
        key = key.substr(dot + 1);
    }
    return {algorithm, key, value};
}

// "q0=w,x,y,z" or "algorithm.q0=w,x,y,z": the start attitude (body -> ENU), normalised. Empty
// when `text` names another key; throws UsageError for a malformed, zero or non-finite one.
struct StartArg {
    std::string algorithm;
    Eigen::Quaterniond q0;
};

std::optional<StartArg> parse_start(const std::string& text) {
    const auto eq = text.find('=');
    if (eq == std::string::npos) return std::nullopt;
    std::string key = text.substr(0, eq), algorithm;
    if (const auto dot = key.find('.'); dot != std::string::npos) {
        algorithm = key.substr(0, dot);
        key = key.substr(dot + 1);
    }
    if (key != "q0") return std::nullopt;
    const std::string value = text.substr(eq + 1);
    const std::string why = "--param '" + text + "': q0 must be four finite numbers w,x,y,z, not all zero";
    double c[4] = {};
    const char* p = value.data();
    const char* const end = value.data() + value.size();
    for (int i = 0; i < 4; ++i) {
        const auto [next, ec] = std::from_chars(p, end, c[i]);
        if (ec != std::errc{} || !std::isfinite(c[i])) throw UsageError(why);
        p = next;
        if (i < 3) {
            if (p == end || *p != ',') throw UsageError(why);
            ++p;
        }
    }
    if (p != end) throw UsageError(why);
    Eigen::Quaterniond q(c[0], c[1], c[2], c[3]);
    const double n = q.norm();
    // A norm that is 0, overflows or underflows has no direction to normalise.
    if (!(std::isfinite(n) && n > 1e-9)) throw UsageError(why);
    q.coeffs() /= n;
    return StartArg{algorithm, q};
}

struct Job {
    const EstimatorInfo* info;
    bool use_mag;
    ParamValues overrides;
    std::unique_ptr<Estimator> estimator;
    std::vector<Eigen::Quaterniond> result;
    std::optional<Eigen::Quaterniond> q0;    ///< --param q0: the start attitude
    std::vector<std::uint8_t> mag_rejected;  ///< --diagnostics only: mag_rejected() per sample
    MagRejectionTracker mag_totals;          ///< --diagnostics only
};

}  // namespace

FuseCommand::FuseCommand(CLI::App& app)
    : sub_(app.add_subcommand("fuse", "run orientation estimators over a recorded IMU CSV")) {
    sub_->add_flag("--list", list_, "list the algorithms, their sensors and parameters, and exit");
    sub_->add_option("--algorithm", algorithm_, "registry name, or 'all' (see --list)");
    sub_->add_flag("--no-mag", no_mag_, "ignore the magnetometer: IMU-only variants");
    sub_->add_option("--param", params_,
                     "key=value (or algorithm.key=value with 'all'); repeatable; q0=W,X,Y,Z starts from that "
                     "attitude (body->ENU, normalised) instead of the first sample's");
    sub_->add_option("--rate", rate_hz_, "force a fixed step of 1/HZ instead of each row's own time difference");
    sub_->add_option("--input", input_, "IMU CSV with t,gx,gy,gz,ax,ay,az,mx,my,mz (s, rad/s, m/s^2, uT)");
    sub_->add_option("--output", output_, "quaternion CSV t,qw,qx,qy,qz (+ algorithm with 'all')");
    sub_->add_flag("--score", score_, "print total/heading/inclination RMSE against qw_true..qz_true (and eval)");
    sub_->add_flag("--diagnostics", diagnostics_,
                   "add a mag_rejected column to --output (1: the update rejected the sample's magnetometer reading) "
                   "and print each algorithm's count of rejected readings on stderr");
}

int FuseCommand::run() {
    if (list_) {
        print_algorithms(std::cout);
        return 0;
    }
    std::vector<Job> jobs;
    try {
        if (algorithm_.empty()) throw UsageError("--algorithm is required (or --list)");
        if (input_.empty()) throw UsageError("--input is required");
        if (output_.empty()) throw UsageError("--output is required");
        if (sub_->count("--rate") && !(rate_hz_ > 0.0 && std::isfinite(rate_hz_))) {
            throw UsageError("--rate must be a positive number of Hz");
        }
        std::error_code ec;
        if (std::filesystem::equivalent(input_, output_, ec)) throw UsageError("--output must not be the --input file");

        const bool all = algorithm_ == "all";
        for (const EstimatorInfo& info : estimator_registry()) {
            if (!all && info.name != algorithm_) continue;
            if (no_mag_ && !info.has_imu_variant()) {
                if (!all) throw UsageError(std::string(info.name) + " needs the magnetometer: it has no --no-mag variant");
                continue;  // 'all' with --no-mag: the algorithms that can do without it
            }
            jobs.push_back({&info, !no_mag_ && info.magnetometer != SensorUse::none, {}, nullptr, {}, {}, {}, {}});
        }
        if (jobs.empty()) {
            std::string known;
            for (const auto& e : estimator_registry()) known += (known.empty() ? "" : ", ") + std::string(e.name);
            throw UsageError("--algorithm: unknown algorithm '" + algorithm_ + "' (known: " + known + ", all)");
        }
        for (const std::string& text : params_) {
            if (const auto start = parse_start(text)) {
                if (start->algorithm.empty() && all) {
                    throw UsageError("--param '" + text + "': with --algorithm all, name the algorithm: ALGORITHM.q0=W,X,Y,Z");
                }
                bool used = false;
                for (Job& j : jobs) {
                    if (start->algorithm.empty() || start->algorithm == j.info->name) {
                        j.q0 = start->q0;
                        used = true;
                    }
                }
                if (!used) throw UsageError("--param '" + text + "': no algorithm '" + start->algorithm + "' in this run");
                continue;
            }
            const ParamArg p = parse_param(text);
            if (p.algorithm.empty() && all) {
                throw UsageError("--param '" + text + "': with --algorithm all, name the algorithm: ALGORITHM.KEY=VALUE");
            }
            bool used = false;
            for (Job& j : jobs) {
                if (p.algorithm.empty() || p.algorithm == j.info->name) {
                    j.overrides[p.key] = p.value;
                    used = true;
                }
            }
            if (!used) throw UsageError("--param '" + text + "': no algorithm '" + p.algorithm + "' in this run");
        }
        for (Job& j : jobs) {
            try {
                j.estimator = build_estimator(j.info->name, j.use_mag, j.overrides);
            } catch (const std::invalid_argument& e) {
                throw UsageError(std::string("--param: ") + e.what());
            }
        }
    } catch (const UsageError& e) {
        std::cerr << "reckon-gateway fuse: " << e.what() << "\n";
        return 2;
    }

    ImuRecording rec;
    try {
        rec = parse_imu_csv(read_text_file(input_));
    } catch (const CsvError& e) {
        std::cerr << "reckon-gateway fuse: " << input_ << ": " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "reckon-gateway fuse: --input " << e.what() << "\n";
        return 1;
    }
    if (score_ && !rec.has_truth()) {
        std::cerr << "reckon-gateway fuse: --score needs the truth columns qw_true,qx_true,qy_true,qz_true in "
                  << input_ << "\n";
        return 1;
    }

    // Each estimator runs on its own over the same samples: spread them over the cores.
    const std::optional<double> rate = sub_->count("--rate") ? std::optional<double>(rate_hz_) : std::nullopt;
    const unsigned workers = std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(), static_cast<unsigned>(jobs.size())));
    std::vector<std::thread> threads;
    for (unsigned w = 0; w < workers; ++w) {
        threads.emplace_back([&, w] {
            for (std::size_t i = w; i < jobs.size(); i += workers) {
                Job& j = jobs[i];
                if (!diagnostics_) {
                    j.result = run_estimator(*j.estimator, rec.samples, rate, j.q0);
                    continue;
                }
                DiagnosedRun run = run_estimator_diagnosed(*j.estimator, rec.samples, rate, j.q0);
                j.result = std::move(run.orientations);
                j.mag_rejected = std::move(run.mag_rejected);
                j.mag_totals = run.totals;
            }
        });
    }
    for (auto& t : threads) t.join();

    // Write next to the destination and rename when complete: a failed run leaves any previous
    // output as it was, never a half-written file.
    try {
        PartialFile out(output_, "--output");
        std::vector<double> t(rec.samples.size());
        for (std::size_t i = 0; i < t.size(); ++i) t[i] = rec.samples[i].t_s;
        QuaternionCsvWriter writer(out.file(), algorithm_ == "all", diagnostics_);
        for (const Job& j : jobs) writer.rows(t, j.result, j.info->name, j.mag_rejected);
        writer.finish();
        out.commit();
    } catch (const std::exception& e) {
        const std::string what = e.what();
        std::cerr << "reckon-gateway fuse: " << (what.rfind("--output", 0) == 0 ? "" : "--output " + output_ + ": ") << what
                  << "\n";
        return 1;
    }

    if (diagnostics_) {
        // On stderr: stdout keeps the --score table as it always was.
        for (const Job& j : jobs) {
            const MagRejectionTracker& m = j.mag_totals;
            char line[200];
            if (!j.estimator->uses_magnetometer()) {
                std::snprintf(line, sizeof line, "reckon-gateway fuse: %s: mag_rejected 0 (does not use the magnetometer)\n",
                              std::string(j.info->name).c_str());
            } else {
                const double pct = m.mag_samples > 0 ? 100.0 * static_cast<double>(m.rejected_samples) / static_cast<double>(m.mag_samples) : 0.0;
                std::snprintf(line, sizeof line,
                              "reckon-gateway fuse: %s: mag_rejected %llu of %llu samples with a magnetometer reading (%.1f %%)\n",
                              std::string(j.info->name).c_str(), static_cast<unsigned long long>(m.rejected_samples),
                              static_cast<unsigned long long>(m.mag_samples), pct);
            }
            std::cerr << line;
        }
    }

    if (score_) {
        struct Row {
            std::string name;
            OrientationRmse rmse;
        };
        std::vector<Row> rows;
        for (const Job& j : jobs) {
            rows.push_back({std::string(j.info->name) + (j.use_mag || j.info->magnetometer == SensorUse::none ? "" : " (imu)"),
                            orientation_rmse(j.result, rec.truth, rec.eval)});
        }
        std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.rmse.total_deg < b.rmse.total_deg; });
        std::cout << "algorithm          total_deg  heading_deg  inclination_deg  samples\n";
        for (const Row& r : rows) {
            char line[160];
            std::snprintf(line, sizeof line, "%-18s %9.3f  %11.3f  %15.3f  %7zu\n", r.name.c_str(), r.rmse.total_deg,
                          r.rmse.heading_deg, r.rmse.inclination_deg, r.rmse.samples);
            std::cout << line;
        }
        if (!rows.empty() && rows.front().rmse.samples == 0) {
            std::cerr << "reckon-gateway fuse: no sample has both a truth and eval = 1: nothing was scored\n";
            return 1;
        }
    }
    return 0;
}

}  // namespace reckon::gateway
