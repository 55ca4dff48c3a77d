#include "gateway/commands/analyze_command.hpp"
#include "gateway/commands/flag_text.hpp"
#include "gateway/commands/parallel_for.hpp"
#include "gateway/commands/progress_bar.hpp"
#include "gateway/commands/seed_group.hpp"

#include "common/calib/calibration_error.hpp"
#include "common/calib/calibration_json.hpp"
#include "common/data/imu_csv.hpp"
#include "common/eval/experiment_study.hpp"
#include "common/nav/gyro_bias_prior.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/nav/pipelines.hpp"
#include "common/sim/experiments.hpp"
#include "common/calib/calibration_procedure.hpp"
#include "common/fusion/default_estimator.hpp"
#include "common/sim/magnetic_environment.hpp"
#include "gateway/analysis/dataset.hpp"
#include "gateway/analysis/error_table.hpp"
#include "gateway/analysis/partial_file.hpp"
#include "gateway/analysis/text_file.hpp"
#include "gateway/analysis/track_plot.hpp"
#include "gateway/analysis/truth_shape.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace reckon::gateway {
namespace {

std::vector<std::string> registry_names() {
    std::vector<std::string> names;
    for (const EstimatorInfo& info : estimator_registry()) names.emplace_back(info.name);
    return names;
}

/// `all` or a comma-separated list of registry names, in the order given. With the magnetometer
/// off, `all` leaves out the algorithms that need it (named in `skipped`); naming one is an error.
std::vector<std::string> parse_algorithms(const std::string& text, bool use_mag, std::vector<std::string>& skipped) {
    std::vector<std::string> names;
    if (text == "all") {
        for (const EstimatorInfo& info : estimator_registry()) {
            if (!use_mag && !info.has_imu_variant()) skipped.emplace_back(info.name);
            else names.emplace_back(info.name);
        }
        return names;
    }
    return parse_name_list(text, "--algorithms", [&](const std::string& name) {
        const EstimatorInfo* info = find_estimator(name);
        if (!info) {
            throw UsageError("--algorithms: unknown algorithm '" + name + "' (known: " + joined(registry_names()) + "; or all)");
        }
        if (!use_mag && !info->has_imu_variant()) throw UsageError(name + " needs the magnetometer: it has no --no-mag variant");
    });
}

/// --experiments: a comma-separated subset of the study's experiments (`dataset` false: names
/// sim::make_experiment knows as ground paths) or of a dataset's runs (`dataset` true: the NAME
/// of seedS-NAME.csv, checked against the folder later), each once; empty: none named.
std::vector<std::string> parse_experiments(const std::string& text, bool dataset) {
    if (text.empty()) return {};
    return parse_name_list(text, "--experiments", [&](const std::string& name) {
        if (dataset) {
            if (name.empty() || name.find('/') != std::string::npos || name == kFigure8) {
                throw UsageError("--experiments: '" + name + "' is not the name of a run (seedS-NAME.csv)");
            }
            return;
        }
        const auto e = sim::make_experiment(name);
        if (!e || e->kind != sim::ExperimentKind::ground_path) {
            throw UsageError("--experiments: unknown experiment '" + name + "' (known: " + joined(sim::experiment_names()) +
                             "; line-L, triangle-L, square-L take any side L in m)");
        }
    });
}

/// A name made safe for a file name: anything but letters, digits, '.', '-' and '_' becomes '_'.
std::string file_part(const std::string& s) {
    std::string out;
    for (const char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' ? c : '_';
    return out.empty() ? "_" : out;
}

template <typename... Args>
std::string fmt(const char* format, Args... args) {
    char line[160];
    std::snprintf(line, sizeof line, format, args...);
    return line;
}

/// Writes one plot to `dir/<label>-<nav>-<algorithm>.svg` (replacing the file whole).
void write_plot(const std::filesystem::path& dir, const std::string& label, const std::string& nav,
                const std::string& algorithm, const std::vector<Eigen::Vector3d>& track, const Polyline& truth,
                const TrackError& error, const ErrorRow& row) {
    TrackPlot plot;
    plot.title = algorithm + ", " + label + ", " + nav + " pipeline";
    plot.subtitle = "displacement " + fmt("%.3g m (%.2f %%)", row.displacement_m, row.displacement_pct) + ", turn " +
                    fmt("%.3g m (%.2f %%)", row.turn_m, row.turn_pct) + ", final " +
                    fmt("%.3g m (%.2f %%)", row.final_m, row.final_pct);
    plot.truth = truth;
    plot.track.reserve(track.size());
    for (const auto& p : track) plot.track.push_back(p.head<2>());
    plot.corners = error.corners;
    const std::string svg = render_track_svg(plot);
    const std::filesystem::path path = dir / (file_part(label) + "-" + file_part(nav) + "-" + file_part(algorithm) + ".svg");
    write_file_atomically(path, svg, "--plots");
}

const char* vehicle_text(Vehicle v) { return vehicle_name(v).data(); }

}  // namespace

AnalyzeCommand::AnalyzeCommand(CLI::App& app)
    : sub_(app.add_subcommand("analyze", "rank estimators by the thesis's position errors (tables 8-21), with SVG plots")) {
    sub_->add_option("--input", input_, "IMU CSV t,gx,gy,gz,ax,ay,az,mx,my,mz (s, rad/s, m/s^2, uT), or a node's raw log");
    sub_->add_option("--shape", shape_, "the true path by experiment name: line-L, triangle-L, square-L, spiral, squares");
    sub_->add_option("--truth-shape", truth_shape_, "the true path as JSON {\"vertices\": [[x, y], ...], \"length_m\": L}");
    sub_->add_flag("--all-experiments", all_experiments_, "simulate the eleven experiments of the thesis and rank overall");
    sub_->add_option("--algorithms", algorithms_, "all (default) or a comma-separated list of estimators (see fuse --list)");
    sub_->add_option("--nav", nav_, "pipeline: strapdown or thesis (default: strapdown; both with --all-experiments)");
    sub_->add_option("--vehicle", vehicle_, "board (default; ground-vehicle constraint), foot (stance updates), free");
    sub_->add_flag("--no-mag", no_mag_, "ignore the magnetometer (IMU-only variants; estimators that need it are left out)");
    sub_->add_option("--calibration", calibration_, "calibration JSON (reckon-gateway calibrate) applied to every sample");
    sub_->add_option("--format", format_, "md (default: Markdown tables), csv or json");
    sub_->add_option("--plots", plots_, "directory for one SVG per track: <shape>-<nav>-<algorithm>.svg");
    sub_->add_flag("--per-experiment", per_experiment_, "with --all-experiments and md: also each experiment's table (8-18)");
    sub_->add_option("--seed", seed_, "with --all-experiments: simulated unit and noise, 0..2^64-1 (default 1)");
    sub_->add_option("--rate", rate_, "with --all-experiments: sample rate in Hz, 20-1000 (default 20)");
    sub_->add_option("--mag-calibration", mag_calibration_,
                     "with --all-experiments: ellipsoid (default), minmax (the thesis's) or none, fitted on a simulated figure-eight");
    sub_->add_option("--accel-calibration", accel_calibration_,
                     "with --all-experiments: none (default), six-position or ellipsoid, fitted on the simulated calib-accel poses, "
                     "or dance, fitted on the same simulated figure-eight as the magnetometer");
    sub_->add_option("--gyro-calibration", gyro_calibration_,
                     "with --all-experiments: none (default) or still-mean, from the simulated calib-accel poses");
    sub_->add_option("--experiments", experiments_,
                     "with --all-experiments: a comma-separated subset (default the eleven: see simulate --list)");
    sub_->add_option("--dataset", dataset_,
                     "a folder of seedS-EXP.csv[.gz] runs with seedS-EXP.shape.json (and .truth.csv[.gz]) and each seed's "
                     "seedS-figure8.csv[.gz]: calibrate, navigate with the defaults and score every run");
    sub_->add_option("--seeds", seed_groups_,
                     "with --dataset: a group of seeds [LABEL=]S,S,... (repeat for more groups, e.g. --seeds tuning=1,2 "
                     "--seeds validation=3,4); means are given per group (default: every seed found, one group)");
    sub_->add_option("--mag-env", mag_env_,
                     "with --all-experiments: magnetic surroundings of the runs, none (default), floor or scooter (see simulate)");
    sub_->add_option("--bias-from", bias_from_,
                     "gyro bias from each recording's starting rest only (start, as the live node) or from its "
                     "leading and trailing rests, interpolated (rests), as navigate; default: rests for foot, else start");
    sub_->add_option("--jobs", jobs_, "threads (default: one per core)");
}

int AnalyzeCommand::run() {
    if (!dataset_.empty()) return run_dataset();
    return all_experiments_ ? run_study() : run_recording();
}

namespace {

struct CommonChoices {
    Vehicle vehicle = Vehicle::board;
    std::vector<std::string> algorithms, skipped;
    unsigned jobs = 1;
    /// --bias-from; none given: the vehicle's default (StudyOptions::bias_from).
    std::optional<GyroBiasSource> bias_from;
};

CommonChoices common_choices(const std::string& format, const std::string& vehicle, const std::string& algorithms,
                             bool use_mag, const std::string& jobs, const std::string& bias_from) {
    CommonChoices c;
    if (!bias_from.empty()) {
        c.bias_from = parse_gyro_bias_source(bias_from);
        if (!c.bias_from) throw UsageError("--bias-from '" + bias_from + "': expected start or rests");
    }
    if (format != "md" && format != "csv" && format != "json") throw UsageError("--format '" + format + "': expected md, csv or json");
    const auto v = parse_vehicle(vehicle);
    if (!v) throw UsageError("--vehicle '" + vehicle + "': expected board, foot or free");
    c.vehicle = *v;
    c.algorithms = parse_algorithms(algorithms, use_mag, c.skipped);
    if (c.algorithms.empty()) throw UsageError("--algorithms: no estimator left to run");
    if (jobs.empty()) {
        c.jobs = std::max(1u, std::thread::hardware_concurrency());
    } else {
        const auto j = parse_number<unsigned>(jobs);
        if (!j || *j < 1 || *j > 256) throw UsageError("--jobs must be 1..256, got '" + jobs + "'");
        c.jobs = *j;
    }
    return c;
}

void note_skipped(const std::vector<std::string>& skipped) {
    if (!skipped.empty()) {
        std::cerr << "reckon-gateway analyze: --no-mag: left out " << joined(skipped) << " (they need the magnetometer)\n";
    }
}

/// Creates the plot directory up front, so that a bad one fails before any work.
std::optional<std::filesystem::path> plot_dir(const std::string& plots) {
    if (plots.empty()) return std::nullopt;
    std::error_code ec;
    std::filesystem::create_directories(plots, ec);
    if (ec || !std::filesystem::is_directory(plots)) {
        throw std::runtime_error("--plots " + plots + ": cannot create the directory" + (ec ? ": " + ec.message() : ""));
    }
    return std::filesystem::path(plots);
}

}  // namespace

int AnalyzeCommand::run_recording() {
    CommonChoices c;
    std::string label;
    std::optional<sim::Experiment> named;
    try {
        if (input_.empty()) throw UsageError("--input is required (or --all-experiments)");
        if (shape_.empty() && truth_shape_.empty()) throw UsageError("--shape NAME or --truth-shape FILE is required with --input");
        for (const char* flag : {"--seed", "--rate", "--mag-calibration", "--accel-calibration", "--gyro-calibration",
                                 "--mag-env"}) {
            if (sub_->count(flag)) throw UsageError(std::string(flag) + " only applies to --all-experiments");
        }
        for (const char* flag : {"--per-experiment", "--experiments"}) {
            if (sub_->count(flag)) throw UsageError(std::string(flag) + " only applies to --all-experiments and --dataset");
        }
        if (sub_->count("--seeds")) throw UsageError("--seeds only applies to --dataset");
        if (nav_.empty()) nav_ = "strapdown";
        if (nav_ != "strapdown" && nav_ != "thesis") throw UsageError("--nav '" + nav_ + "': expected strapdown or thesis");
        c = common_choices(format_, vehicle_, algorithms_, !no_mag_, jobs_, bias_from_);
        if (!shape_.empty()) {
            named = sim::make_experiment(shape_);
            if (!named || named->kind != sim::ExperimentKind::ground_path) {
                throw UsageError("--shape: unknown shape '" + shape_ + "' (known: " + joined(sim::experiment_names()) +
                                 "; line-L, triangle-L, square-L take any side L in m)");
            }
            label = shape_;
        } else {
            label = std::filesystem::path(truth_shape_).stem().string();
        }
    } catch (const UsageError& e) {
        std::cerr << "reckon-gateway analyze: " << e.what() << "\n";
        return 2;
    }

    // Inputs: a problem with any file is exit 1, naming the file.
    StudyRun run;
    std::optional<std::filesystem::path> plots;
    try {
        TruthShape truth;
        if (!truth_shape_.empty()) {
            try {
                truth = parse_truth_shape(read_text_file(truth_shape_));
            } catch (const std::exception& e) {
                throw std::runtime_error("--truth-shape " + truth_shape_ + ": " + e.what());
            }
        } else {
            truth.path.vertices = named->vertices_m;
            truth.length_m = named->length_m;
        }
        Calibration calibration;
        if (!calibration_.empty()) {
            try {
                from_json(nlohmann::json::parse(read_text_file(calibration_)), calibration);
            } catch (const std::exception& e) {
                throw std::runtime_error("--calibration " + calibration_ + ": " + e.what());
            }
        }
        ImuRecording rec;
        try {
            rec = parse_imu_csv(read_text_file(input_));
        } catch (const CsvError& e) {
            throw std::runtime_error(input_ + ": " + e.what());
        } catch (const std::exception& e) {
            throw std::runtime_error(std::string("--input ") + e.what());
        }
        if (rec.samples.size() < 2) throw std::runtime_error(input_ + ": fewer than two samples: nothing to navigate");
        for (ImuSample& s : rec.samples) {
            s = apply(calibration, s);
            if (no_mag_) s.mag_uT.reset();
        }
        run.experiment = label;
        run.rate_hz = estimate_rate_hz(rec.samples);
        run.gyro_bias_prior_sigma_rads = gyro_bias_prior_sigma_rads(calibration);
        run.samples = std::move(rec.samples);
        run.truth = truth.path;
        run.true_legs_m = truth.legs_m;
        run.length_m = truth.length_m;
        plots = plot_dir(plots_);
    } catch (const std::exception& e) {
        std::cerr << "reckon-gateway analyze: " << e.what() << "\n";
        return 1;
    }
    note_skipped(c.skipped);

    StudyOptions options;
    options.nav = nav_;
    options.vehicle = c.vehicle;
    options.use_mag = !no_mag_;
    options.rate_hz = run.rate_hz;
    options.bias_from = c.bias_from;
    std::vector<ErrorRow> rows(c.algorithms.size());
    try {
        parallel_for(c.algorithms.size(), c.jobs, [&](std::size_t i) {
            const ExperimentResult r = navigate_study_run(run, c.algorithms[i], options);
            rows[i] = error_row(r);
            if (plots) write_plot(*plots, label, nav_, c.algorithms[i], r.track, r.truth, r.error, rows[i]);
        });
    } catch (const std::exception& e) {
        std::cerr << "reckon-gateway analyze: " << e.what() << "\n";
        return 1;
    }
    rank_by_displacement(rows);

    if (format_ == "csv") {
        std::cout << kCsvHeader << "\n";
        write_csv_rows(std::cout, nav_, label, run.length_m, rows, false);
    } else if (format_ == "json") {
        nlohmann::json j = {{"input", input_},
                            {"shape", label},
                            {"nav", nav_},
                            {"vehicle", vehicle_text(c.vehicle)},
                            {"magnetometer", !no_mag_},
                            {"samples", run.samples.size()},
                            {"rate_hz", run.rate_hz},
                            {"length_m", run.length_m},
                            {"results", json_rows(rows, false)}};
        j["average"] = json_rows({average_row(rows)}, false).front();
        for (const char* per_track : {"rank", "true_corners", "stops", "legs"}) j["average"].erase(per_track);
        std::cout << j.dump(2) << "\n";
    } else {
        std::cout << "## " << label << ": " << nav_ << " pipeline, " << vehicle_text(c.vehicle) << ", magnetometer "
                  << (no_mag_ ? "off" : "on") << "\n\n"
                  << input_ << ": " << run.samples.size() << " samples at " << fmt("%.4g Hz; true path %.4g m", run.rate_hz, run.length_m)
                  << " (" << run.truth.vertices.size() << " vertices, "
                  << (run.true_legs_m.empty() ? polyline_legs_m(run.truth).size() : run.true_legs_m.size())
                  << " legs). Ranked by displacement error; percentages of the path length; a leg's error is its length "
                     "between the track's stops against the true leg's.\n\n";
        write_markdown_table(std::cout, rows, TableKind::experiment);
    }
    return 0;
}

int AnalyzeCommand::run_study() {
    CommonChoices c;
    StudyOptions base;
    std::vector<std::string> navs, experiments;
    try {
        for (const char* flag : {"--input", "--shape", "--truth-shape", "--calibration"}) {
            if (sub_->count(flag)) throw UsageError(std::string(flag) + " does not apply to --all-experiments (it simulates its own runs)");
        }
        if (sub_->count("--seeds")) throw UsageError("--seeds only applies to --dataset (--all-experiments takes one --seed)");
        if (nav_.empty() || nav_ == "both") navs = {"strapdown", "thesis"};
        else if (nav_ == "strapdown" || nav_ == "thesis") navs = {nav_};
        else throw UsageError("--nav '" + nav_ + "': expected strapdown, thesis or both");
        c = common_choices(format_, vehicle_, algorithms_, !no_mag_, jobs_, bias_from_);
        const auto seed = parse_number<std::uint64_t>(seed_);
        if (!seed) throw UsageError("--seed must be a whole number 0..18446744073709551615, got '" + seed_ + "'");
        const auto rate = parse_number<double>(rate_);
        if (!rate || !(*rate >= 20.0 && *rate <= 1000.0)) throw UsageError("--rate must be 20..1000 Hz, got '" + rate_ + "'");
        const auto methods = mag_calibration_names();
        if (std::find(methods.begin(), methods.end(), mag_calibration_) == methods.end()) {
            throw UsageError("--mag-calibration '" + mag_calibration_ + "': expected " + joined(methods));
        }
        const auto accel_methods = accel_calibration_names();
        if (std::find(accel_methods.begin(), accel_methods.end(), accel_calibration_) == accel_methods.end()) {
            throw UsageError("--accel-calibration '" + accel_calibration_ + "': expected " + joined(accel_methods));
        }
        const auto gyro_methods = gyro_calibration_names();
        if (std::find(gyro_methods.begin(), gyro_methods.end(), gyro_calibration_) == gyro_methods.end()) {
            throw UsageError("--gyro-calibration '" + gyro_calibration_ + "': expected " + joined(gyro_methods));
        }
        experiments = parse_experiments(experiments_, false);
        if (experiments.empty()) experiments = sim::experiment_names();
        base.seed = *seed;
        base.rate_hz = *rate;
        base.vehicle = c.vehicle;
        base.use_mag = !no_mag_;
        base.bias_from = c.bias_from;
        base.mag_calibration = mag_calibration_;
        base.accel_calibration = accel_calibration_;
        base.gyro_calibration = gyro_calibration_;
        if (!sim::parse_mag_environment(mag_env_)) {
            throw UsageError("--mag-env '" + mag_env_ + "': expected " + joined(sim::mag_environment_names()));
        }
        base.mag_env = mag_env_;
    } catch (const UsageError& e) {
        std::cerr << "reckon-gateway analyze: " << e.what() << "\n";
        return 2;
    }
    note_skipped(c.skipped);

    const std::size_t ne = experiments.size(), nn = navs.size(), na = c.algorithms.size();
    std::vector<StudyRun> runs(ne);
    // rows[nav][experiment][algorithm]
    std::vector<std::vector<std::vector<ErrorRow>>> rows(nn, std::vector<std::vector<ErrorRow>>(ne, std::vector<ErrorRow>(na)));
    try {
        const std::optional<std::filesystem::path> plots = plot_dir(plots_);
        const Calibration calibration = study_calibration(base);
        Progress progress(ne + ne * nn * na, "analyze");
        parallel_for(ne, c.jobs, [&](std::size_t e) {
            runs[e] = simulate_study_run(experiments[e], calibration, base);
            progress.step("simulated " + experiments[e]);
        });
        parallel_for(ne * nn * na, c.jobs, [&](std::size_t k) {
            // Longest runs first spreads the work best: experiments are listed short to long.
            const std::size_t e = ne - 1 - k / (nn * na), n = (k / na) % nn, a = k % na;
            StudyOptions options = base;
            options.nav = navs[n];
            const ExperimentResult r = navigate_study_run(runs[e], c.algorithms[a], options);
            rows[n][e][a] = error_row(r);
            if (plots) write_plot(*plots, experiments[e], navs[n], c.algorithms[a], r.track, r.truth, r.error, rows[n][e][a]);
            progress.step(navs[n] + " " + experiments[e] + " " + c.algorithms[a]);
        });
        progress.finish();
    } catch (const CalibrationRefused& e) {
        std::cerr << "reckon-gateway analyze: a simulated calibration was refused: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "reckon-gateway analyze: " << e.what() << "\n";
        return 1;
    }

    const std::string mag_text = no_mag_                        ? "magnetometer off"
                                 : mag_calibration_ == "none" ? "magnetometer uncalibrated"
                                                              : "magnetometer calibrated by the " + mag_calibration_ +
                                                                    " fit on a simulated figure-eight" +
                                                                    (accel_calibration_ == "none" ? std::string()
                                                                     : accel_calibration_ == "dance"
                                                                         ? std::string(", accelerometer by the dance fit on the same figure-eight")
                                                                         : ", accelerometer by " + accel_calibration_) +
                                                                    (gyro_calibration_ == "none" ? std::string()
                                                                                                 : ", gyro by " + gyro_calibration_) +
                                                                    ((accel_calibration_ == "none" || accel_calibration_ == "dance") &&
                                                                             gyro_calibration_ == "none"
                                                                         ? std::string()
                                                                         : " on the simulated calib-accel poses");
    const std::string default_algorithm = default_study_algorithm();
    if (format_ == "csv") {
        std::cout << kCsvHeader << "\n";
        for (std::size_t n = 0; n < nn; ++n) {
            for (std::size_t e = 0; e < ne; ++e) {
                std::vector<ErrorRow> ranked = rows[n][e];
                rank_by_displacement(ranked);
                write_csv_rows(std::cout, navs[n], experiments[e], runs[e].length_m, ranked, false);
            }
            std::vector<ErrorRow> overall = mean_rows(rows[n]);
            rank_by_displacement(overall);
            write_csv_rows(std::cout, navs[n], "mean", 0.0, overall, true);
        }
        return 0;
    }
    if (format_ == "json") {
        nlohmann::json j = {{"seed", base.seed},
                            {"rate_hz", base.rate_hz},
                            {"vehicle", vehicle_text(c.vehicle)},
                            {"magnetometer", !no_mag_},
                            {"mag_calibration", no_mag_ ? "none" : mag_calibration_},
                            {"accel_calibration", accel_calibration_},
                            {"gyro_calibration", gyro_calibration_},
                            {"pipelines", nlohmann::json::array()}};
        for (std::size_t n = 0; n < nn; ++n) {
            nlohmann::json p = {{"nav", navs[n]}, {"experiments", nlohmann::json::array()}};
            for (std::size_t e = 0; e < ne; ++e) {
                std::vector<ErrorRow> ranked = rows[n][e];
                rank_by_displacement(ranked);
                p["experiments"].push_back(
                    {{"experiment", experiments[e]}, {"length_m", runs[e].length_m}, {"results", json_rows(ranked, false)}});
            }
            std::vector<ErrorRow> overall = mean_rows(rows[n]);
            rank_by_displacement(overall);
            p["overall"] = json_rows(overall, true);
            p["average"] = json_rows({average_row(overall)}, true).front();
            p["average"].erase("rank");
            j["pipelines"].push_back(std::move(p));
        }
        std::cout << j.dump(2) << "\n";
        return 0;
    }

    std::cout << "# analyze --all-experiments\n\n"
              << ne << " simulated experiments (" << joined(experiments) << "), seed " << base.seed << ", "
              << fmt("%.4g Hz", base.rate_hz) << ", "
              << vehicle_text(c.vehicle) << ", " << mag_text << (mag_env_ == "none" ? "" : ", magnetic surroundings " + mag_env_)
              << "; " << na
              << " estimators. Percentages are of each path's length; means are over the experiments.\n";
    for (std::size_t n = 0; n < nn; ++n) {
        std::cout << "\n## " << navs[n] << " pipeline\n\n### Overall ranking by displacement error (tables 19-20)\n\n";
        std::vector<ErrorRow> overall = mean_rows(rows[n]);
        rank_by_displacement(overall);
        write_markdown_table(std::cout, overall, TableKind::overall);
        std::cout << "\n### Ranked by turn error (table 21)\n\n";
        rank_by_turn(overall);
        write_markdown_table(std::cout, overall, TableKind::by_turn);
        const auto d = std::find(c.algorithms.begin(), c.algorithms.end(), default_algorithm);
        if (d != c.algorithms.end()) {
            const std::size_t a = static_cast<std::size_t>(d - c.algorithms.begin());
            std::cout << "\n### " << default_algorithm << " (the default estimator) per experiment\n\n";
            std::vector<ErrorRow> by_experiment;
            std::vector<double> lengths;
            for (std::size_t e = 0; e < ne; ++e) {
                by_experiment.push_back(rows[n][e][a]);
                lengths.push_back(runs[e].length_m);
            }
            write_markdown_by_experiment(std::cout, experiments, lengths, by_experiment);
        }
        if (per_experiment_) {
            for (std::size_t e = 0; e < ne; ++e) {
                std::cout << "\n### " << experiments[e] << " (" << fmt("%.4g m", runs[e].length_m) << ")\n\n";
                std::vector<ErrorRow> ranked = rows[n][e];
                rank_by_displacement(ranked);
                write_markdown_table(std::cout, ranked, TableKind::experiment);
            }
        }
    }
    return 0;
}

namespace {

/// One run's rows: [nav][algorithm], unranked.
struct DatasetOutcome {
    const DatasetRun* run = nullptr;
    double length_m = 0.0;
    std::vector<std::vector<ErrorRow>> rows;
};

std::string truth_cell(const ErrorRow& r) { return r.has_truth_final ? fmt("%.2f", r.truth_final_pct) : std::string("–"); }

std::string pct_cell(double v) { return std::isfinite(v) ? fmt("%.2f", v) : std::string("n/a"); }

/// Means of one group over a set of runs for one pipeline: per algorithm, ranked.
std::vector<ErrorRow> group_means(const std::vector<const DatasetOutcome*>& outcomes, std::size_t nav) {
    std::vector<std::vector<ErrorRow>> per_run;
    for (const DatasetOutcome* o : outcomes) per_run.push_back(o->rows[nav]);
    std::vector<ErrorRow> means = mean_rows(per_run);
    rank_by_displacement(means);
    return means;
}

}  // namespace

int AnalyzeCommand::run_dataset() {
    CommonChoices c;
    std::vector<std::string> navs, experiments;
    std::vector<SeedGroup> groups;
    try {
        if (all_experiments_) throw UsageError("--dataset and --all-experiments are two different studies: choose one");
        for (const char* flag : {"--input", "--shape", "--truth-shape", "--calibration", "--seed", "--rate", "--mag-calibration",
                                 "--gyro-calibration", "--mag-env"}) {
            if (sub_->count(flag)) {
                throw UsageError(std::string(flag) +
                                 " does not apply to --dataset (its runs, shapes and figure-eights are the folder's; the "
                                 "magnetometer is calibrated by the ellipsoid fit, the accelerometer with --accel-calibration dance)");
            }
        }
        // The one calibration motion a dataset has is the figure-eight: the accelerometer can be
        // fitted on it too (method dance), or left as the unit reads it.
        if (accel_calibration_ != "none" && accel_calibration_ != "dance") {
            throw UsageError("--accel-calibration '" + accel_calibration_ +
                             "' with --dataset: expected none or dance (the figure-eight is the dataset's only calibration motion)");
        }
        if (accel_calibration_ == "dance" && no_mag_) {
            throw UsageError("--accel-calibration dance with --no-mag: the dance is read from the figure-eight the magnetometer is "
                             "calibrated on; drop --no-mag");
        }
        if (nav_.empty()) navs = {"strapdown"};  // navigate's default
        else if (nav_ == "both") navs = {"strapdown", "thesis"};
        else if (nav_ == "strapdown" || nav_ == "thesis") navs = {nav_};
        else throw UsageError("--nav '" + nav_ + "': expected strapdown, thesis or both");
        const auto v = parse_vehicle(vehicle_);
        if (!v) throw UsageError("--vehicle '" + vehicle_ + "': expected board, foot or free");
        // navigate's default estimator unless the algorithms are named.
        const std::string algorithms = sub_->count("--algorithms") ? algorithms_ : std::string(default_estimator_for(*v, !no_mag_));
        c = common_choices(format_, vehicle_, algorithms, !no_mag_, jobs_, bias_from_);
        for (const std::string& g : seed_groups_) groups.push_back(parse_seed_group(g));
        experiments = parse_experiments(experiments_, true);
    } catch (const UsageError& e) {
        std::cerr << "reckon-gateway analyze: " << e.what() << "\n";
        return 2;
    }
    note_skipped(c.skipped);

    const std::filesystem::path dir(dataset_);
    std::vector<DatasetRun> runs;
    std::map<std::uint64_t, Calibration> calibrations;
    std::vector<DatasetOutcome> outcomes;
    try {
        const Dataset d = scan_dataset(dir);
        std::set<std::uint64_t> found;
        for (const DatasetRun& r : d.runs) found.insert(r.seed);
        if (groups.empty()) {
            if (found.empty()) {
                throw std::runtime_error("--dataset " + dataset_ + ": no runs found (seedS-NAME.csv[.gz] with seedS-NAME.shape.json)");
            }
            groups.push_back({"all seeds", std::vector<std::uint64_t>(found.begin(), found.end())});
            groups.back().label = "seeds " + seed_label(groups.back().seeds);
        }
        std::set<std::uint64_t> chosen;
        for (const SeedGroup& g : groups) chosen.insert(g.seeds.begin(), g.seeds.end());
        for (const std::uint64_t seed : chosen) {
            if (!found.count(seed)) {
                throw std::runtime_error("--dataset " + dataset_ + ": no runs for seed " + std::to_string(seed) + " (seed" +
                                         std::to_string(seed) + "-NAME.csv[.gz] with seed" + std::to_string(seed) +
                                         "-NAME.shape.json)");
            }
            for (const std::string& name : experiments) {
                const bool there = std::any_of(d.runs.begin(), d.runs.end(),
                                               [&](const DatasetRun& r) { return r.seed == seed && r.experiment == name; });
                if (!there) {
                    const std::string stem = "seed" + std::to_string(seed) + "-" + name;
                    throw std::runtime_error("--dataset " + dataset_ + ": --experiments " + name + ": no " +
                                             (dir / (stem + ".csv[.gz]")).string() + " with " +
                                             (dir / (stem + ".shape.json")).string());
                }
            }
        }
        for (const DatasetRun& r : d.runs) {
            if (!chosen.count(r.seed)) continue;
            if (!experiments.empty() && std::find(experiments.begin(), experiments.end(), r.experiment) == experiments.end()) continue;
            runs.push_back(r);
        }
        if (runs.empty()) throw std::runtime_error("--dataset " + dataset_ + ": no runs found for the seeds and experiments chosen");
        // The magnetometer is calibrated by the fit `calibrate --mag` uses, on the seed's
        // own figure-eight.
        if (!no_mag_) {
            for (const std::uint64_t seed : chosen) {
                const auto eight = d.figure8.find(seed);
                if (eight == d.figure8.end()) {
                    throw std::runtime_error("--dataset " + dataset_ + ": seed " + std::to_string(seed) + " has no figure-eight " +
                                             (dir / ("seed" + std::to_string(seed) + "-figure8.csv[.gz]")).string() +
                                             " to calibrate the magnetometer on");
                }
                ImuRecording rec;
                try {
                    rec = parse_imu_csv(read_text_file(eight->second));
                } catch (const CsvError& e) {
                    throw std::runtime_error(eight->second.string() + ": " + e.what());
                }
                Calibration cal;
                try {
                    calibrate_part(CalibrationPart::mag, "ellipsoid", rec.samples, eight->second.filename().string(), cal);
                } catch (const CalibrationRefused& e) {
                    throw std::runtime_error("the magnetometer calibration refused " + eight->second.string() + ": " + e.what());
                }
                if (accel_calibration_ == "dance") {
                    try {
                        calibrate_part(CalibrationPart::accel, "dance", rec.samples, eight->second.filename().string(), cal);
                    } catch (const CalibrationRefused& e) {
                        throw std::runtime_error("the accelerometer calibration (dance) refused " + eight->second.string() + ": " +
                                                 e.what());
                    }
                }
                calibrations.emplace(seed, std::move(cal));
            }
        }
    } catch (const std::exception& e) {
        std::cerr << "reckon-gateway analyze: " << e.what() << "\n";
        return 1;
    }

    const std::size_t nn = navs.size(), na = c.algorithms.size();
    outcomes.resize(runs.size());
    try {
        const std::optional<std::filesystem::path> plots = plot_dir(plots_);
        Progress progress(runs.size(), "analyze");
        parallel_for(runs.size(), c.jobs, [&](std::size_t k) {
            const DatasetRun& dr = runs[k];
            TruthShape shape;
            try {
                shape = parse_truth_shape(read_text_file(dr.shape));
            } catch (const std::exception& e) {
                throw std::runtime_error(dr.shape.string() + ": " + e.what());
            }
            std::optional<Eigen::Vector3d> truth_end;
            if (dr.truth) {
                try {
                    truth_end = last_truth_position(read_text_file(*dr.truth));
                } catch (const std::exception& e) {
                    throw std::runtime_error(dr.truth->string() + ": " + e.what());
                }
            }
            ImuRecording rec;
            try {
                rec = parse_imu_csv(read_text_file(dr.imu));
            } catch (const CsvError& e) {
                throw std::runtime_error(dr.imu.string() + ": " + e.what());
            }
            if (rec.samples.size() < 2) throw std::runtime_error(dr.imu.string() + ": fewer than two samples: nothing to navigate");
            const Calibration calibration = no_mag_ ? Calibration{} : calibrations.at(dr.seed);
            StudyRun run;
            run.experiment = dr.experiment;
            for (ImuSample& s : rec.samples) {
                s = apply(calibration, s);
                if (no_mag_) s.mag_uT.reset();
            }
            run.rate_hz = estimate_rate_hz(rec.samples);
            run.gyro_bias_prior_sigma_rads = gyro_bias_prior_sigma_rads(calibration);
            run.samples = std::move(rec.samples);
            run.truth = shape.path;
            run.true_legs_m = shape.legs_m;
            run.length_m = shape.length_m;
            DatasetOutcome& o = outcomes[k];
            o.run = &dr;
            o.length_m = run.length_m;
            o.rows.assign(nn, std::vector<ErrorRow>(na));
            for (std::size_t n = 0; n < nn; ++n) {
                StudyOptions options;
                options.nav = navs[n];
                options.vehicle = c.vehicle;
                options.use_mag = !no_mag_;
                options.rate_hz = run.rate_hz;
                options.bias_from = c.bias_from;
                for (std::size_t a = 0; a < na; ++a) {
                    const ExperimentResult r = navigate_study_run(run, c.algorithms[a], options);
                    ErrorRow row = error_row(r);
                    if (truth_end && !r.track.empty()) {
                        row.has_truth_final = true;
                        row.truth_final_m = (r.track.back() - *truth_end).norm();
                        row.truth_final_pct = run.length_m > 0.0 ? row.truth_final_m / run.length_m * 100.0 : ErrorRow::kNone;
                    }
                    if (plots) {
                        write_plot(*plots, "seed" + std::to_string(dr.seed) + "-" + dr.experiment, navs[n], c.algorithms[a], r.track,
                                   r.truth, r.error, row);
                    }
                    o.rows[n][a] = std::move(row);
                }
            }
            progress.step("seed" + std::to_string(dr.seed) + "-" + dr.experiment);
        });
        progress.finish();
    } catch (const std::exception& e) {
        std::cerr << "reckon-gateway analyze: " << e.what() << "\n";
        return 1;
    }

    // Per group: its runs, in (seed, experiment) order, and its experiments in first-seen order.
    std::vector<std::vector<const DatasetOutcome*>> members(groups.size());
    for (std::size_t g = 0; g < groups.size(); ++g) {
        for (const std::uint64_t seed : groups[g].seeds) {
            for (const DatasetOutcome& o : outcomes) {
                if (o.run->seed == seed) members[g].push_back(&o);
            }
        }
    }
    std::vector<std::string> names;  // every experiment, in the folder's order
    for (const DatasetOutcome& o : outcomes) {
        if (std::find(names.begin(), names.end(), o.run->experiment) == names.end()) names.push_back(o.run->experiment);
    }
    auto of_experiment = [&](std::size_t g, const std::string& name) {
        std::vector<const DatasetOutcome*> v;
        for (const DatasetOutcome* o : members[g]) {
            if (o->run->experiment == name) v.push_back(o);
        }
        return v;
    };
    const std::string calibrated =
        no_mag_ ? "magnetometer off"
        : accel_calibration_ == "dance"
            ? "magnetometer (ellipsoid) and accelerometer (dance) calibrated on each seed's figure-eight, nothing else calibrated"
            : "magnetometer calibrated by the ellipsoid fit on each seed's figure-eight, nothing else calibrated";

    if (format_ == "csv") {
        std::cout << kCsvHeader << ",group,seed,truth_final_m,truth_final_pct,worst_final_pct\n";
        auto tail = [](const std::string& group, const std::string& seed, const ErrorRow& r, bool mean) {
            return ',' + group + ',' + seed + ',' + (r.has_truth_final ? csv_number(r.truth_final_m) : "") + ',' +
                   (r.has_truth_final ? csv_number(r.truth_final_pct) : "") + ',' + (mean ? csv_number(r.worst_final_pct) : "");
        };
        for (std::size_t g = 0; g < groups.size(); ++g) {
            for (const DatasetOutcome* o : members[g]) {
                for (std::size_t n = 0; n < nn; ++n) {
                    std::vector<ErrorRow> ranked = o->rows[n];
                    rank_by_displacement(ranked);
                    for (std::size_t i = 0; i < ranked.size(); ++i) {
                        std::cout << csv_cells(navs[n], o->run->experiment, i + 1, o->length_m, ranked[i], false)
                                  << tail(groups[g].label, std::to_string(o->run->seed), ranked[i], false) << "\n";
                    }
                }
            }
            for (std::size_t n = 0; n < nn; ++n) {
                if (per_experiment_) {
                    for (const std::string& name : names) {
                        const auto runs_of = of_experiment(g, name);
                        if (runs_of.empty()) continue;
                        const std::vector<ErrorRow> means = group_means(runs_of, n);
                        for (std::size_t i = 0; i < means.size(); ++i) {
                            std::cout << csv_cells(navs[n], name, i + 1, runs_of.front()->length_m, means[i], true)
                                      << tail(groups[g].label, "", means[i], true) << "\n";
                        }
                    }
                }
                const std::vector<ErrorRow> means = group_means(members[g], n);
                for (std::size_t i = 0; i < means.size(); ++i) {
                    std::cout << csv_cells(navs[n], "mean", i + 1, 0.0, means[i], true) << tail(groups[g].label, "", means[i], true)
                              << "\n";
                }
            }
        }
        return 0;
    }
    if (format_ == "json") {
        nlohmann::json j = {{"dataset", dataset_},
                            {"vehicle", vehicle_text(c.vehicle)},
                            {"magnetometer", !no_mag_},
                            {"mag_calibration", no_mag_ ? "none" : "ellipsoid"},
                            {"navs", navs},
                            {"algorithms", c.algorithms},
                            {"groups", nlohmann::json::array()}};
        for (std::size_t g = 0; g < groups.size(); ++g) {
            nlohmann::json group = {{"label", groups[g].label}, {"seeds", groups[g].seeds}, {"runs", nlohmann::json::array()},
                                    {"means", nlohmann::json::array()}, {"experiments", nlohmann::json::array()}};
            for (const DatasetOutcome* o : members[g]) {
                nlohmann::json run = {{"seed", o->run->seed},
                                      {"experiment", o->run->experiment},
                                      {"length_m", o->length_m},
                                      {"truth", o->run->truth.has_value()},
                                      {"pipelines", nlohmann::json::array()}};
                for (std::size_t n = 0; n < nn; ++n) {
                    std::vector<ErrorRow> ranked = o->rows[n];
                    rank_by_displacement(ranked);
                    run["pipelines"].push_back({{"nav", navs[n]}, {"results", json_rows(ranked, false)}});
                }
                group["runs"].push_back(std::move(run));
            }
            for (std::size_t n = 0; n < nn; ++n) {
                group["means"].push_back({{"nav", navs[n]}, {"runs", members[g].size()}, {"results", json_rows(group_means(members[g], n), true)}});
            }
            for (const std::string& name : names) {
                const auto runs_of = of_experiment(g, name);
                if (runs_of.empty()) continue;
                nlohmann::json e = {{"experiment", name}, {"length_m", runs_of.front()->length_m}, {"pipelines", nlohmann::json::array()}};
                for (std::size_t n = 0; n < nn; ++n) e["pipelines"].push_back({{"nav", navs[n]}, {"results", json_rows(group_means(runs_of, n), true)}});
                group["experiments"].push_back(std::move(e));
            }
            j["groups"].push_back(std::move(group));
        }
        std::cout << j.dump(2) << "\n";
        return 0;
    }

    std::cout << "# analyze --dataset " << dataset_ << "\n\n"
              << runs.size() << " runs (" << joined(names) << "); " << calibrated << "; navigated through " << joined(navs)
              << ", " << vehicle_text(c.vehicle) << ", " << joined(c.algorithms)
              << ". Percentages are of each course's length. Final: the last estimated point against the course's end; "
                 "truth final: against the truth file's last position. Leg: each leg's length between the track's stops "
                 "against the true leg's (mean, worst; signed < 0 is shrunk).\n\n"
              << "## Side by side: means per group of seeds\n\n"
              << "| group | seeds | runs | nav | rank | algorithm | displacement [%] | turn [%] | final [%] | worst final [%] | truth final [%] | leg [%] | worst leg [%] | signed leg [%] | corners matched |\n"
              << "|---|---|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    bool any_mismatch = false;
    for (std::size_t g = 0; g < groups.size(); ++g) {
        for (std::size_t n = 0; n < nn; ++n) {
            const std::vector<ErrorRow> means = group_means(members[g], n);
            for (std::size_t i = 0; i < means.size(); ++i) {
                const ErrorRow& r = means[i];
                any_mismatch = any_mismatch || !r.corners_match;
                std::cout << "| " << groups[g].label << " | " << seed_list(groups[g].seeds) << " | " << members[g].size() << " | "
                          << navs[n] << " | " << (i + 1) << " | " << r.algorithm << " | " << pct_cell(r.displacement_pct) << " | "
                          << pct_cell(r.turn_pct) << " | " << pct_cell(r.final_pct) << " | " << pct_cell(r.worst_final_pct) << " | "
                          << truth_cell(r) << " | " << markdown_leg(r, &ErrorRow::leg_error_pct, true) << " | "
                          << pct_cell(r.worst_leg_error_pct) << " | " << pct_cell(r.signed_leg_error_pct) << " | "
                          << markdown_corners(r, true) << " |\n";
            }
        }
    }
    if (any_mismatch) {
        std::vector<ErrorRow> marked(1);
        marked[0].corners_match = false;
        std::cout << markdown_corner_footnote(marked, true);
    }
    if (per_experiment_) {
        for (std::size_t n = 0; n < nn; ++n) {
            for (const std::string& algorithm : c.algorithms) {
                std::cout << "\n## Per experiment: " << algorithm << ", " << navs[n] << " (means over each group's seeds)\n\n| experiment |";
                for (const SeedGroup& g : groups) std::cout << " " << g.label << ": final [%] | leg [%] | worst leg [%] |";
                std::cout << "\n|---|";
                for (std::size_t g = 0; g < groups.size(); ++g) std::cout << "---:|---:|---:|";
                std::cout << "\n";
                for (const std::string& name : names) {
                    std::cout << "| " << name << " |";
                    for (std::size_t g = 0; g < groups.size(); ++g) {
                        const auto runs_of = of_experiment(g, name);
                        const std::vector<ErrorRow> means = runs_of.empty() ? std::vector<ErrorRow>{} : group_means(runs_of, n);
                        const auto r = std::find_if(means.begin(), means.end(), [&](const ErrorRow& x) { return x.algorithm == algorithm; });
                        if (r == means.end()) {
                            std::cout << " – | – | – |";
                            continue;
                        }
                        std::cout << " " << pct_cell(r->final_pct) << (r->corners_match ? "" : " \u2020") << " | "
                                  << markdown_leg(*r, &ErrorRow::leg_error_pct, true) << " | " << pct_cell(r->worst_leg_error_pct) << " |";
                    }
                    std::cout << "\n";
                }
            }
        }
    }
    for (std::size_t g = 0; g < groups.size(); ++g) {
        std::cout << "\n## Runs: " << groups[g].label << "\n\n"
                  << "| seed | experiment | length [m] | nav | rank | algorithm | displacement [%] | turn [%] | final [%] | truth final [%] | leg [%] | worst leg [%] | signed leg [%] | corners |\n"
                  << "|---:|---|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        std::vector<ErrorRow> all;
        for (const DatasetOutcome* o : members[g]) {
            for (std::size_t n = 0; n < nn; ++n) {
                std::vector<ErrorRow> ranked = o->rows[n];
                rank_by_displacement(ranked);
                for (std::size_t i = 0; i < ranked.size(); ++i) {
                    const ErrorRow& r = ranked[i];
                    all.push_back(r);
                    std::cout << "| " << o->run->seed << " | " << o->run->experiment << " | " << fmt("%.1f", o->length_m) << " | "
                              << navs[n] << " | " << (i + 1) << " | " << r.algorithm << " | " << pct_cell(r.displacement_pct)
                              << " | " << pct_cell(r.turn_pct) << " | " << pct_cell(r.final_pct) << " | " << truth_cell(r) << " | "
                              << markdown_leg(r, &ErrorRow::leg_error_pct, false) << " | "
                              << markdown_leg(r, &ErrorRow::worst_leg_error_pct, false) << " | "
                              << markdown_leg(r, &ErrorRow::signed_leg_error_pct, false) << " | " << markdown_corners(r, false)
                              << " |\n";
                }
            }
        }
        std::cout << markdown_corner_footnote(all, false);
    }
    return 0;
}

}  // namespace reckon::gateway
