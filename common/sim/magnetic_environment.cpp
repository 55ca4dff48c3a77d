#include "common/sim/magnetic_environment.hpp"

#include "common/sim/splitmix64.hpp"
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace reckon::sim {
namespace {

/// mu0 / (4 pi) = 1e-7 T m / A, in uT m^3 / (A m^2).
constexpr double kMu0Over4Pi_uT_m3_per_Am2 = 0.1;
/// mu0 / (2 pi), for the field of a long straight conductor, in uT m / A.
constexpr double kMu0Over2Pi_uT_m_per_A = 0.2;
constexpr double kStandardGravity_mps2 = 9.80665;
/// The sensor rides this high above the floor (a board's deck) [m]; the trajectory's z = 0 is
/// the sensor, so the floor is at z = -kDeckHeight_m.
constexpr double kDeckHeight_m = 0.1;

// The same spreading of one seed into independent streams as the IMU's (splitmix64), with a
// stream of its own, so that the environment shifts no sensor draw.
constexpr std::uint64_t kFloorStream = 0x666c6f6f72ULL;  // "floor"
constexpr std::uint64_t kMotorStream = 0x6d6f746f72ULL;  // "motor"

/// Uniform on [lo, hi] from the generator's top 53 bits (the same numbers with every standard
/// library, unlike std::uniform_real_distribution).
double uniform(std::mt19937_64& g, double lo, double hi) {
    const double u = static_cast<double>(g() >> 11) * 0x1p-53;
    return lo + (hi - lo) * u;
}

/// A direction uniform on the sphere (Archimedes: z uniform, azimuth uniform).
Eigen::Vector3d random_direction(std::mt19937_64& g) {
    const double z = uniform(g, -1.0, 1.0);
    const double phi = uniform(g, 0.0, 2.0 * std::numbers::pi);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
}

/// A moment of the size that makes `peak_uT` at distance `closest_m` on its axis (where a
/// dipole's field is largest, 2 mu0/(4 pi) |m| / r^3), pointing partly along the earth's field
/// (what the field induces in soft iron) and partly anywhere (what the steel keeps).
Eigen::Vector3d moment_for(std::mt19937_64& g, double peak_uT, double closest_m, const Eigen::Vector3d& earth_dir) {
    const double induced = uniform(g, 0.5, 1.0);
    const double remanent = uniform(g, 0.0, 1.0);
    Eigen::Vector3d dir = induced * earth_dir + remanent * random_direction(g);
    dir = dir.norm() > 1e-6 ? dir.normalized() : earth_dir;
    const double size_Am2 = peak_uT * closest_m * closest_m * closest_m / (2.0 * kMu0Over4Pi_uT_m3_per_Am2);
    return size_Am2 * dir;
}

/// The closest the sensor comes to `p` along the course (straight legs at the sensor's height z = 0).
double closest_approach_m(const Eigen::Vector3d& p, const std::vector<Eigen::Vector2d>& vertices_m) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < vertices_m.size(); ++i) {
        const Eigen::Vector2d a = vertices_m[i - 1], ab = vertices_m[i] - a;
        const double l2 = ab.squaredNorm();
        const double t = l2 > 0.0 ? std::clamp((p.head<2>() - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
        const Eigen::Vector2d q = a + t * ab;
        best = std::min(best, std::hypot((p.head<2>() - q).norm(), p.z()));
    }
    return best;
}

// The floor's objects, per leg of the course. Counts and sizes are of an ordinary paved or
// concrete floor: rebar, pipes and covers under it every few metres, and a bicycle, a bin or a
// railing beside it every several metres, each a few uT where the board passes closest. The
// start (where the user calibrated and the board rests first) is kept clean: the pipeline
// learns the undisturbed field there. An object's size is set by the field it makes where the
// board passes closest on the whole course (legs of a spiral or of adjacent squares run close to
// each other's objects).
constexpr double kBuriedEvery_m = 5.0;
constexpr double kBesideEvery_m = 8.0;
/// No object makes more than this at the start point [uT]: well under the AK8963's noise.
constexpr double kMaxAtStart_uT = 0.1;
/// Standing objects closer than this to any leg would be in the way (the board passes beside
/// them, not through them) [m].
constexpr double kBesideMinClearance_m = 0.8;

}  // namespace

std::optional<MagEnvironmentKind> parse_mag_environment(std::string_view name) noexcept {
    if (name == "none") return MagEnvironmentKind::none;
    if (name == "floor") return MagEnvironmentKind::floor;
    if (name == "scooter") return MagEnvironmentKind::scooter;
    return std::nullopt;
}

std::string_view mag_environment_name(MagEnvironmentKind kind) noexcept {
    switch (kind) {
        case MagEnvironmentKind::none: return "none";
        case MagEnvironmentKind::floor: return "floor";
        case MagEnvironmentKind::scooter: return "scooter";
    }
    return "none";
}

std::vector<std::string> mag_environment_names() { return {"none", "floor", "scooter"}; }

Eigen::Vector3d MagneticDipole::field_uT(const Eigen::Vector3d& at_m) const noexcept {
    const Eigen::Vector3d r = at_m - pos_m;
    const double d = r.norm();
    // Inside the object the point-dipole picture does not hold; the course never goes there.
    if (d < 1e-3) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d u = r / d;
    return kMu0Over4Pi_uT_m3_per_Am2 * (3.0 * moment_Am2.dot(u) * u - moment_Am2) / (d * d * d);
}

double ScooterMotor::current_A(const TruePose& p) const noexcept {
    const double speed = p.vel_mps.norm();
    const Eigen::Vector3d forward = p.q_body_to_enu * Eigen::Vector3d::UnitX();
    const double a_forward = p.acc_mps2.dot(forward);
    // Standing still (or turning on the spot) the motor is asked for nothing. Rolling
    // resistance and drag only act while the wheels turn.
    const double rolling = speed > 0.0 ? rolling_coefficient * mass_kg * kStandardGravity_mps2 : 0.0;
    const double drag = 0.5 * air_density_kgpm3 * drag_area_m2 * speed * speed;
    const double force_N = mass_kg * a_forward + rolling + drag;
    return force_N * wheel_radius_m / torque_constant_NmpA;
}

Eigen::Vector3d ScooterMotor::field_body_uT(const TruePose& p) const noexcept {
    const double i = current_A(p);
    const double d = cable_offset_body_m.norm();
    if (i == 0.0 || d < 1e-3) return Eigen::Vector3d::Zero();
    // Current along +x; at the sensor (the cable is at `cable_offset`, so the sensor is at
    // -cable_offset from it) the field circles the cable: direction x^ cross (-offset)^.
    const Eigen::Vector3d circling = Eigen::Vector3d::UnitX().cross(-cable_offset_body_m / d);
    return kMu0Over2Pi_uT_m_per_A * i / d * circling;
}

MagneticEnvironment MagneticEnvironment::make(MagEnvironmentKind kind, const std::vector<Eigen::Vector2d>& vertices_m,
                                              const Eigen::Vector3d& earth_field_enu_uT, std::uint64_t seed) {
    MagneticEnvironment env;
    env.kind_ = kind;
    if (kind == MagEnvironmentKind::none) return env;
    const Eigen::Vector3d earth_dir =
        earth_field_enu_uT.norm() > 0.0 ? Eigen::Vector3d(earth_field_enu_uT.normalized()) : Eigen::Vector3d::UnitY();

    std::mt19937_64 g(splitmix64(seed ^ kFloorStream));
    const Eigen::Vector3d start = vertices_m.empty() ? Eigen::Vector3d::Zero()
                                                     : Eigen::Vector3d(vertices_m.front().x(), vertices_m.front().y(), 0.0);
    auto keep_if_start_clean = [&](const MagneticDipole& d) {
        if (d.field_uT(start).norm() <= kMaxAtStart_uT) env.dipoles_.push_back(d);
    };
    for (std::size_t i = 1; i < vertices_m.size(); ++i) {
        const Eigen::Vector2d a = vertices_m[i - 1], b = vertices_m[i];
        const double length = (b - a).norm();
        if (length <= 0.0) continue;
        const Eigen::Vector2d along = (b - a) / length;
        const Eigen::Vector2d left(-along.y(), along.x());
        // Every draw is made whether the object is kept or not, so that one object's fate does
        // not move the others.
        const auto buried = static_cast<int>(std::max(1.0, std::round(length / kBuriedEvery_m)));
        for (int k = 0; k < buried; ++k) {
            const double s = uniform(g, 0.0, length);
            const double lateral = uniform(g, -0.5, 0.5);
            const double depth = uniform(g, 0.2, 0.6);  // below the floor [m]
            const double peak = uniform(g, 2.0, 6.0);   // where the board passes closest [uT]
            const Eigen::Vector2d at = a + s * along + lateral * left;
            const Eigen::Vector3d pos(at.x(), at.y(), -kDeckHeight_m - depth);
            const Eigen::Vector3d m = moment_for(g, peak, closest_approach_m(pos, vertices_m), earth_dir);
            keep_if_start_clean({pos, m});
        }
        const auto beside = static_cast<int>(std::max(1.0, std::round(length / kBesideEvery_m)));
        for (int k = 0; k < beside; ++k) {
            const double s = uniform(g, 0.0, length);
            const double side = uniform(g, 0.0, 1.0) < 0.5 ? -1.0 : 1.0;
            const double offset = side * uniform(g, 1.0, 2.0);
            const double height = uniform(g, 0.0, 1.0);  // above the floor [m]
            const double peak = uniform(g, 2.0, 5.0);
            const Eigen::Vector2d at = a + s * along + offset * left;
            const Eigen::Vector3d pos(at.x(), at.y(), height - kDeckHeight_m);
            const double closest = closest_approach_m(pos, vertices_m);
            const Eigen::Vector3d m = moment_for(g, peak, closest, earth_dir);
            if (closest >= kBesideMinClearance_m) keep_if_start_clean({pos, m});
        }
    }
    // Steel standing next to a stop halfway round (a tank, a pillar, a parked car's wheel), at the
    // sensor's height, outside the corner so that neither leg runs into it: the board rests,
    // turns and rests again in its field.
    if (vertices_m.size() >= 2) {
        const std::size_t k = vertices_m.size() / 2;
        const Eigen::Vector2d corner = vertices_m[k];
        const Eigen::Vector2d in = (corner - vertices_m[k - 1]).normalized();
        Eigen::Vector2d outward = in;
        if (k + 1 < vertices_m.size()) {
            const Eigen::Vector2d out = (vertices_m[k + 1] - corner).normalized();
            const Eigen::Vector2d bisector = in - out;
            outward = bisector.norm() > 1e-6 ? Eigen::Vector2d(bisector.normalized()) : Eigen::Vector2d(-in.y(), in.x());
        }
        const double jitter = uniform(g, -0.5, 0.5);  // rad
        const Eigen::Vector2d dir(std::cos(jitter) * outward.x() - std::sin(jitter) * outward.y(),
                                  std::sin(jitter) * outward.x() + std::cos(jitter) * outward.y());
        const double distance = uniform(g, 0.6, 0.9);
        const double peak = uniform(g, 4.0, 8.0);
        const Eigen::Vector2d at = corner + distance * dir;
        const Eigen::Vector3d pos(at.x(), at.y(), 0.0);
        const double closest = std::min(distance, closest_approach_m(pos, vertices_m));
        env.dipoles_.push_back({pos, moment_for(g, peak, closest, earth_dir)});
        env.steel_stop_vertex_ = k;
    }

    if (kind == MagEnvironmentKind::scooter) {
        std::mt19937_64 gm(splitmix64(seed ^ kMotorStream));
        ScooterMotor motor;
        // The cable runs under the deck, somewhat to one side: 0.25-0.4 m from the sensor.
        const double d = uniform(gm, 0.25, 0.4);
        const double angle = uniform(gm, -0.7, 0.7);  // about x, from straight below [rad]
        motor.cable_offset_body_m = Eigen::Vector3d(0.0, d * std::sin(angle), -d * std::cos(angle));
        env.motor_ = motor;
    }
    return env;
}

Eigen::Vector3d MagneticEnvironment::world_field_uT(const Eigen::Vector3d& pos_m) const noexcept {
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const MagneticDipole& d : dipoles_) b += d.field_uT(pos_m);
    return b;
}

Eigen::Vector3d MagneticEnvironment::body_field_uT(const TruePose& p, bool on_wheels) const noexcept {
    if (!motor_ || !on_wheels) return Eigen::Vector3d::Zero();
    return motor_->field_body_uT(p);
}

}  // namespace reckon::sim
