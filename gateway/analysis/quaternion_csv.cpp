#include "gateway/analysis/quaternion_csv.hpp"

#include <charconv>
#include <stdexcept>

namespace reckon::gateway {
namespace {

constexpr std::size_t kFlushAt = 1 << 20;

char* put(char* p, char* end, double v, int precision) {
    const auto r = std::to_chars(p, end, v, std::chars_format::general, precision);
    return r.ptr;
}

}  // namespace

QuaternionCsvWriter::QuaternionCsvWriter(std::FILE* out, bool with_algorithm, bool with_mag_rejected)
    : out_(out), with_algorithm_(with_algorithm), with_mag_rejected_(with_mag_rejected) {
    buffer_.reserve(kFlushAt + 512);
    const std::string_view header = with_algorithm ? "t,qw,qx,qy,qz,algorithm" : "t,qw,qx,qy,qz";
    buffer_.insert(buffer_.end(), header.begin(), header.end());
    const std::string_view extra = with_mag_rejected ? ",mag_rejected\n" : "\n";
    buffer_.insert(buffer_.end(), extra.begin(), extra.end());
}

void QuaternionCsvWriter::rows(std::span<const double> t_s, std::span<const Eigen::Quaterniond> q,
                               std::string_view algorithm, std::span<const std::uint8_t> mag_rejected) {
    if (with_mag_rejected_ && mag_rejected.size() != q.size()) {
        throw std::invalid_argument("QuaternionCsvWriter: one mag_rejected value per row is required");
    }
    char line[256];
    char* const end = line + sizeof line - algorithm.size() - 4;
    for (std::size_t i = 0; i < q.size(); ++i) {
        // The time as given (shortest round trip); 9 significant digits keep a quaternion to 1e-9.
        char* p = std::to_chars(line, end, t_s[i]).ptr;
        for (const double c : {q[i].w(), q[i].x(), q[i].y(), q[i].z()}) {
            *p++ = ',';
            p = put(p, end, c, 9);
        }
        if (with_algorithm_) {
            *p++ = ',';
            for (const char ch : algorithm) *p++ = ch;
        }
        if (with_mag_rejected_) {
            *p++ = ',';
            *p++ = mag_rejected[i] != 0 ? '1' : '0';
        }
        *p++ = '\n';
        buffer_.insert(buffer_.end(), line, p);
        if (buffer_.size() >= kFlushAt) flush_buffer();
    }
}

void QuaternionCsvWriter::flush_buffer() {
    if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), out_) != buffer_.size()) failed_ = true;
    buffer_.clear();
}

void QuaternionCsvWriter::finish() {
    flush_buffer();
    if (std::fflush(out_) != 0) failed_ = true;
    if (failed_) throw std::runtime_error("could not write the output (disk full?)");
}

}  // namespace reckon::gateway
