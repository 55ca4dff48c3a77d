#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

namespace reckon {

/// A recording that cannot give a trustworthy calibration. The message says what was wrong
/// and what to redo, e.g. "the sensor moved during the still period (gyro std 0.034 rad/s >
/// 0.010): hold it still and redo".
class CalibrationRefused : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// printf-style text for a CalibrationRefused message: the numbers the user needs to redo it.
template <class... Args>
std::string refusal_text(const char* fmt, Args... args) {
    const int n = std::snprintf(nullptr, 0, fmt, args...);
    if (n <= 0) return {};
    std::string text(static_cast<std::size_t>(n), '\0');
    std::snprintf(text.data(), text.size() + 1, fmt, args...);
    return text;
}

/// A calibration file (JSON) with a missing, mistyped or out-of-range field; the message names
/// the key, e.g. "calibration: key 'mag.soft_iron' must be a 3x3 array of numbers".
class CalibrationFormatError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace reckon
