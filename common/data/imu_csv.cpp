#include "common/data/imu_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace reckon {
namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
}

// Into a vector reused from row to row: it grows to the widest line's cells, at most
// kMaxCsvLineBytes + 1 (a line of commas; the line is bounded before it gets here).
void split_cells(std::string_view line, std::vector<std::string_view>& cells) {
    cells.clear();
    while (true) {
        const auto comma = line.find(',');
        cells.push_back(trim(line.substr(0, comma)));
        if (comma == std::string_view::npos) break;
        line.remove_prefix(comma + 1);
    }
}

// A cell as an error message shows it: at most kCsvQuotedCellBytes, and only printable ASCII
// (anything else as \xNN), so that a huge or binary cell cannot flood or garble a terminal.
std::string quoted(std::string_view cell) {
    std::string out = "'";
    for (const char ch : cell.substr(0, kCsvQuotedCellBytes)) {
        const auto c = static_cast<unsigned char>(ch);
        if (c >= 0x20 && c < 0x7f && c != '\'' && c != '\\') {
            out += ch;
        } else {
            char hex[5];
            std::snprintf(hex, sizeof hex, "\\x%02x", c);
            out += hex;
        }
    }
    if (cell.size() > kCsvQuotedCellBytes) return out + "…' (" + std::to_string(cell.size()) + " bytes)";
    return out + "'";
}

// Truth columns may mark a gap (occluded markers) with an empty cell or "nan".
bool missing(std::string_view cell) {
    return cell.empty() || cell == "nan" || cell == "NaN" || cell == "NAN";
}

enum Col { t, gx, gy, gz, ax, ay, az, mx, my, mz, qw, qx, qy, qz, ev, px, py, pz, kColumns };
constexpr std::array<std::string_view, kColumns> kNames = {"t",  "gx", "gy", "gz", "ax", "ay",
                                                           "az", "mx", "my", "mz", "qw_true", "qx_true",
                                                           "qy_true", "qz_true", "eval", "x_true", "y_true", "z_true"};

struct Bound {
    double max_abs;
    const char* why;
};
// The unit quaternion's components lie in [-1, 1]; 1.01 matches the norm tolerance below.
constexpr double kMaxQuaternionComponent = 1.01;
constexpr Bound kTimeBound{kMaxTime_s, "1e10 s (epoch ms, us or ns written as seconds?)"};
constexpr Bound kGyroBound{kMaxGyro_rads, "38.4 rad/s: the MPU-9250's ±2000 °/s full scale + 10 %; deg/s written as rad/s?"};
constexpr Bound kAccBound{kMaxAcc_mps2, "172.6 m/s²: the MPU-9250's ±16 g full scale + 10 %; mg or g written as m/s²?"};
constexpr Bound kMagBound{kMaxMag_uT, "5403 µT: the AK8963's ±4912 µT full scale + 10 %; nT or mG written as µT?"};
constexpr Bound kQuaternionBound{kMaxQuaternionComponent, "1.01: a component of a unit quaternion"};
constexpr Bound kPositionBound{kMaxPosition_m, "1e7 m"};
constexpr std::array<Bound, kColumns> kBounds = {
    kTimeBound,       kGyroBound,       kGyroBound,       kGyroBound,      kAccBound,
    kAccBound,        kAccBound,        kMagBound,        kMagBound,       kMagBound,
    kQuaternionBound, kQuaternionBound, kQuaternionBound, kQuaternionBound, Bound{1.0, "1 (eval is read as 0 or 1, never as a number)"},
    kPositionBound,   kPositionBound,   kPositionBound};

constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

// The lines of the text with their 1-based numbers, blank ones skipped; a line longer than
// kMaxCsvLineBytes is refused after looking at no more than that many bytes of it.
class Lines {
public:
    explicit Lines(std::string_view text) : text_(text) {}

    bool next(std::string_view& line) {
        while (!text_.empty()) {
            ++number_;
            const auto nl = text_.substr(0, kMaxCsvLineBytes + 1).find('\n');
            if (nl == std::string_view::npos && text_.size() > kMaxCsvLineBytes) {
                throw CsvError(number_, "", "line longer than " + std::to_string(kMaxCsvLineBytes) +
                                                " bytes (a row of every known column is under 400)");
            }
            line = text_.substr(0, nl);
            text_ = nl == std::string_view::npos ? std::string_view{} : text_.substr(nl + 1);
            if (!trim(line).empty()) return true;
        }
        return false;
    }
    std::size_t number() const noexcept { return number_; }

private:
    std::string_view text_;
    std::size_t number_ = 0;
};

// The data rows (header excluded), after checking every line's length and the row limit, so that
// the recording's vectors are sized once: growing them by doubling reserves up to twice the final
// size and copies every sample at each step.
std::size_t count_rows(std::string_view text, std::size_t max_rows) {
    Lines lines(text);
    std::string_view line;
    std::size_t rows = 0;
    if (!lines.next(line)) return 0;
    while (lines.next(line)) {
        if (++rows > max_rows) {
            throw CsvError(lines.number(), "", "more than " + std::to_string(max_rows) +
                                                   " data rows (the most a recording may hold)");
        }
    }
    return rows;
}

}  // namespace

CsvError::CsvError(std::size_t line, std::string column, const std::string& what)
    : std::runtime_error("line " + std::to_string(line) + (column.empty() ? "" : ", column '" + column + "'") + ": " +
                         what),
      line_(line),
      column_(std::move(column)) {}

ImuRecording parse_imu_csv(std::string_view text, std::size_t max_rows) {
    if (text.starts_with(kUtf8Bom)) text.remove_prefix(kUtf8Bom.size());  // spreadsheets write one
    const std::size_t rows = count_rows(text, max_rows);
    Lines lines(text);

    std::string_view header;
    if (!lines.next(header)) throw CsvError(1, "", "empty file: expected a header row t,gx,gy,gz,ax,ay,az,mx,my,mz");
    const std::size_t header_line = lines.number();
    std::vector<std::string_view> cells;
    split_cells(header, cells);
    std::array<int, kColumns> index;
    index.fill(-1);
    for (std::size_t i = 0; i < cells.size(); ++i) {
        for (int c = 0; c < kColumns; ++c) {
            if (cells[i] == kNames[c] && index[c] < 0) index[c] = static_cast<int>(i);
        }
    }
    for (int c = t; c <= mz; ++c) {
        if (index[c] < 0) throw CsvError(header_line, std::string(kNames[c]), "missing column in the header");
    }
    const bool has_truth = index[qw] >= 0 || index[qx] >= 0 || index[qy] >= 0 || index[qz] >= 0;
    if (has_truth) {
        for (int c = qw; c <= qz; ++c) {
            if (index[c] < 0) throw CsvError(header_line, std::string(kNames[c]), "missing column: truth needs all four");
        }
    }
    const bool has_pos = index[px] >= 0 || index[py] >= 0;
    if (has_pos && (index[px] < 0 || index[py] < 0)) {
        throw CsvError(header_line, index[px] < 0 ? "x_true" : "y_true", "missing column: position truth needs x and y");
    }

    ImuRecording rec;
    rec.samples.reserve(rows);
    if (has_truth) rec.truth.reserve(rows);
    if (index[ev] >= 0) rec.eval.reserve(rows);
    if (has_pos) rec.position_truth.reserve(rows);
    std::string_view line;
    while (lines.next(line)) {
        const std::size_t line_no = lines.number();
        split_cells(line, cells);
        auto cell = [&](int c) -> std::string_view {
            const int i = index[c];
            if (i < 0) return {};
            if (static_cast<std::size_t>(i) >= cells.size()) {
                throw CsvError(line_no, std::string(kNames[c]), "row has " + std::to_string(cells.size()) + " cells");
            }
            return cells[static_cast<std::size_t>(i)];
        };
        auto number = [&](int c) -> double {
            const std::string_view s = cell(c);
            double v = 0.0;
            const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
            if (s.empty() || ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(v)) {
                throw CsvError(line_no, std::string(kNames[c]), quoted(s) + " is not a finite number");
            }
            if (std::abs(v) > kBounds[c].max_abs) {
                throw CsvError(line_no, std::string(kNames[c]),
                               quoted(s) + " is out of range (the largest magnitude accepted is " + kBounds[c].why + ")");
            }
            return v;
        };
        auto optional_vector = [&](int c0, bool allow_missing_z) -> std::optional<Eigen::Vector3d> {
            int empty = 0;
            for (int c = c0; c < c0 + 3; ++c) empty += (index[c] < 0 || cell(c).empty()) ? 1 : 0;
            if (empty == 3) return std::nullopt;
            if (allow_missing_z) {  // position truth: a gap in any axis is a gap
                for (int c = c0; c < c0 + 3; ++c) {
                    if (index[c] >= 0 && missing(cell(c))) return std::nullopt;
                }
                return Eigen::Vector3d(number(c0), number(c0 + 1), index[c0 + 2] >= 0 ? number(c0 + 2) : 0.0);
            }
            if (empty != 0) {
                for (int c = c0; c < c0 + 3; ++c) {
                    if (cell(c).empty()) throw CsvError(line_no, std::string(kNames[c]), "empty while the other two are not");
                }
            }
            return Eigen::Vector3d(number(c0), number(c0 + 1), number(c0 + 2));
        };

        ImuSample s;
        s.t_s = number(t);
        if (!rec.samples.empty() && s.t_s < rec.samples.back().t_s) {
            throw CsvError(line_no, "t", "time goes backwards (" + quoted(cell(t)) + " after " +
                                             std::to_string(rec.samples.back().t_s) + ")");
        }
        s.gyro_rads = {number(gx), number(gy), number(gz)};
        s.acc_mps2 = {number(ax), number(ay), number(az)};
        s.mag_uT = optional_vector(mx, false);
        rec.samples.push_back(s);

        if (has_truth) {
            int empty = 0;
            for (int c = qw; c <= qz; ++c) empty += missing(cell(c)) ? 1 : 0;
            if (empty > 0) {
                rec.truth.emplace_back(std::nullopt);  // optical markers occluded
            } else {
                const Eigen::Quaterniond q(number(qw), number(qx), number(qy), number(qz));
                if (std::abs(q.norm() - 1.0) > 0.01) throw CsvError(line_no, "qw_true", "truth quaternion is not unit");
                rec.truth.emplace_back(q.normalized());
            }
        }
        if (index[ev] >= 0) {
            const std::string_view e = cell(ev);
            if (e != "0" && e != "1") throw CsvError(line_no, "eval", quoted(e) + " is not 0 or 1");
            rec.eval.push_back(e == "1");
        }
        if (has_pos) rec.position_truth.push_back(optional_vector(px, true));
    }
    if (rec.samples.empty()) throw CsvError(lines.number(), "", "no data rows after the header");
    return rec;
}

}  // namespace reckon
