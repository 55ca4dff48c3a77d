#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <cstdio>
#include <span>
#include <string_view>
#include <vector>

namespace reckon::gateway {

/// Writes `t,qw,qx,qy,qz[,algorithm][,mag_rejected]` rows fast (std::to_chars, one buffered write per block):
/// `fuse --algorithm all` over an hour at 100 Hz is millions of rows.
class QuaternionCsvWriter {
public:
    /// `out` is an open file; `with_algorithm` adds the algorithm column, `with_mag_rejected` the
    /// mag_rejected column after it (fuse --diagnostics).
    QuaternionCsvWriter(std::FILE* out, bool with_algorithm, bool with_mag_rejected = false);
    /// `mag_rejected` (0 or 1 per row, as many as `q`) is required with `with_mag_rejected` and
    /// ignored without it.
    void rows(std::span<const double> t_s, std::span<const Eigen::Quaterniond> q, std::string_view algorithm,
              std::span<const std::uint8_t> mag_rejected = {});
    /// Flushes; throws std::runtime_error when the disk refused a write.
    void finish();

private:
    void flush_buffer();
    std::FILE* out_;
    bool with_algorithm_;
    bool with_mag_rejected_;
    std::vector<char> buffer_;
    bool failed_ = false;
};

}  // namespace reckon::gateway
