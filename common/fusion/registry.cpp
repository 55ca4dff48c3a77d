#include "common/fusion/registry.hpp"

#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/registrations.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace reckon {

std::span<const EstimatorInfo> estimator_registry() noexcept {
    // Built once from each algorithm's own registration; immutable afterwards.
    static const std::vector<EstimatorInfo> table = [] {
        std::vector<EstimatorInfo> t = all_registrations();
        std::sort(t.begin(), t.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
        return t;
    }();
    return table;
}

const EstimatorInfo* find_estimator(std::string_view name) noexcept {
    for (const EstimatorInfo& info : estimator_registry()) {
        if (info.name == name) return &info;
    }
    return nullptr;
}

ParamValues resolve_params(const EstimatorInfo& info, bool use_magnetometer, const ParamValues& overrides) {
    ParamValues values;
    for (const ParamSpec& p : info.params) {
        values[std::string(p.key)] = use_magnetometer ? p.default_marg : p.default_imu;
    }
    for (const auto& override_entry : overrides) {
        // Named copies, not structured bindings: clang 14 cannot capture a binding in a lambda.
        const std::string& key = override_entry.first;
        const auto& value = override_entry.second;
        const auto spec = std::find_if(info.params.begin(), info.params.end(), [&](const ParamSpec& p) { return p.key == key; });
        if (spec == info.params.end()) {
            std::string known;
            for (const ParamSpec& p : info.params) known += (known.empty() ? "" : ", ") + std::string(p.key);
            throw std::invalid_argument(std::string(info.name) + " has no parameter '" + key + "'" +
                                        (known.empty() ? " (it has none)" : " (it has: " + known + ")"));
        }
        if (!std::isfinite(value) || value < spec->min_value || value > spec->max_value) {
            throw std::invalid_argument(std::string(info.name) + " parameter '" + key + "' must be within " +
                                        std::to_string(spec->min_value) + ".." + std::to_string(spec->max_value) +
                                        " " + std::string(spec->unit) + ", got " + std::to_string(value));
        }
        values[key] = value;
    }
    return values;
}

std::unique_ptr<Estimator> build_estimator(std::string_view name, bool use_magnetometer, const ParamValues& overrides) {
    const EstimatorInfo* info = find_estimator(name);
    if (!info) {
        std::string known;
        for (const auto& e : estimator_registry()) known += (known.empty() ? "" : ", ") + std::string(e.name);
        throw std::invalid_argument("unknown algorithm '" + std::string(name) + "' (known: " + known + ")");
    }
    if (!use_magnetometer && !info->has_imu_variant()) {
        throw std::invalid_argument(std::string(name) + " needs the magnetometer: it has no IMU-only variant");
    }
    if (use_magnetometer && info->magnetometer == SensorUse::none) use_magnetometer = false;
    return info->make(resolve_params(*info, use_magnetometer, overrides), use_magnetometer);
}

std::vector<std::string_view> estimator_names() {
    std::vector<std::string_view> names;
    for (const auto& e : estimator_registry()) names.push_back(e.name);
    return names;
}

std::unique_ptr<Estimator> make_estimator(std::string_view name, bool use_magnetometer) {
    try {
        return build_estimator(name, use_magnetometer);
    } catch (const std::invalid_argument&) {
        return nullptr;
    }
}

}  // namespace reckon
