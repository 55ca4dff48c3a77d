// The named experiments: shapes, lengths, closure, stops at every corner, consistent derivatives.
#include "common/sim/experiments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace reckon::sim {
namespace {

const GroundPath& ground(const Experiment& e) { return dynamic_cast<const GroundPath&>(*e.trajectory); }

double yaw_of(const Eigen::Quaterniond& q) {
    const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
    return std::atan2(x.y(), x.x());
}

TEST(Experiments, EveryNameBuildsAndUnknownNamesDoNot) {
    for (const auto& name : all_experiment_names()) {
        const auto e = make_experiment(name);
        ASSERT_TRUE(e) << name;
        EXPECT_EQ(e->name, name);
        EXPECT_GT(e->trajectory->duration_s(), 0.0) << name;
        ASSERT_FALSE(e->vertices_m.empty()) << name;
        EXPECT_EQ(e->vertices_m.front(), Eigen::Vector2d::Zero()) << name;  // relative to the start
    }
    for (const auto& name : experiment_names()) EXPECT_TRUE(experiment_path(name)) << name;
    for (const auto& name : calibration_motion_names()) {
        EXPECT_FALSE(experiment_path(name)) << name << " is not a ground path";
        EXPECT_EQ(make_experiment(name)->kind, ExperimentKind::calibration);
    }
    for (const char* bad : {"", "spiral-4", "square", "square-0", "square--4", "squares-4", "calib", "circle-4", "Square-4"}) {
        EXPECT_FALSE(make_experiment(bad)) << bad;
    }
    EXPECT_TRUE(make_experiment("square-2.5"));  // any positive side
    EXPECT_NEAR(make_experiment("square-2.5")->length_m, 10.0, 1e-12);
}

TEST(Experiments, ThesisShapesHaveTheirLengths) {
    struct Case {
        const char* name;
        double length_m;
        bool closed;
    };
    const Case cases[] = {
        {"line-4", 4, false},      {"line-16", 16, false},     {"line-28", 28, false},
        {"triangle-4", 12, true},  {"triangle-16", 48, true},  {"triangle-28", 84, true},
        {"square-4", 16, true},    {"square-16", 64, true},    {"square-28", 112, true},
        {"spiral", 148, false},    {"squares", 148, false},
    };
    for (const Case& c : cases) {
        const auto e = make_experiment(c.name);
        ASSERT_TRUE(e) << c.name;
        EXPECT_NEAR(e->length_m, c.length_m, 1e-9) << c.name;
        EXPECT_NEAR(ground(*e).length_m(), c.length_m, 1e-9) << c.name;
        EXPECT_EQ(e->closed, c.closed) << c.name;
        // The polyline is the path's own corner list.
        const auto corners = ground(*e).vertices();
        ASSERT_EQ(corners.size(), e->vertices_m.size()) << c.name;
        for (std::size_t i = 0; i < corners.size(); ++i) EXPECT_LT((corners[i] - e->vertices_m[i]).norm(), 1e-12);
    }
}

TEST(Experiments, GridPathsFollowTheGridLinesInsideThePlatform) {
    for (const auto& corners : {spiral_corners_m(), squares_corners_m()}) {
        for (std::size_t i = 0; i < corners.size(); ++i) {
            const Eigen::Vector2d& c = corners[i];
            for (int k = 0; k < 2; ++k) {
                EXPECT_GE(c[k], 0.0);
                EXPECT_LE(c[k], kGridCells * kGridCell_m);
                EXPECT_EQ(std::fmod(c[k], kGridCell_m), 0.0) << "corner " << i << " is off the grid";
            }
            if (i > 0) {  // every leg runs along one grid line
                const Eigen::Vector2d d = c - corners[i - 1];
                EXPECT_TRUE(d.x() == 0.0 || d.y() == 0.0) << "leg " << i;
                EXPECT_GT(d.norm(), 0.0);
            }
        }
    }
    // 148 m = 37 cell edges: odd, so neither can close on the grid; both end inside it.
    EXPECT_EQ(spiral_corners_m().back(), Eigen::Vector2d(8, 20));
    EXPECT_EQ(squares_corners_m().back(), Eigen::Vector2d(0, 12));
}

TEST(Experiments, SpiralTurnsLeftEveryTimeAndSquaresTurnBothWays) {
    auto turns = [](const std::vector<Eigen::Vector2d>& c) {
        int left = 0, right = 0;
        for (std::size_t i = 2; i < c.size(); ++i) {
            const Eigen::Vector2d a = c[i - 1] - c[i - 2], b = c[i] - c[i - 1];
            const double cross = a.x() * b.y() - a.y() * b.x();
            left += cross > 0;
            right += cross < 0;
        }
        return std::pair{left, right};
    };
    const auto [sl, sr] = turns(spiral_corners_m());
    EXPECT_EQ(sl, 6);
    EXPECT_EQ(sr, 0);
    const auto [ql, qr] = turns(squares_corners_m());
    EXPECT_GT(ql, 0);
    EXPECT_GT(qr, 0);
}

TEST(Experiments, EveryGroundPathStopsAtEveryCornerAndClosesWhereExpected) {
    for (const auto& name : experiment_names()) {
        const auto e = make_experiment(name);
        const GroundPath& p = ground(*e);
        std::size_t corner = 1;
        double t = 0.0;
        const auto& legs = p.legs();
        EXPECT_EQ(legs.front().kind, GroundPath::LegKind::still) << name;  // rest at the start
        for (std::size_t i = 0; i < legs.size(); ++i) {
            t += legs[i].duration_s;
            if (legs[i].kind != GroundPath::LegKind::roll) continue;
            // Arrives at the next corner, at rest, and stays there a while.
            const TruePose end = p.at(t);
            ASSERT_LT(corner, e->vertices_m.size()) << name;
            EXPECT_LT((end.pos_m.head<2>() - e->vertices_m[corner]).norm(), 1e-9) << name << " corner " << corner;
            EXPECT_LT(end.vel_mps.norm(), 1e-9) << name;
            EXPECT_LT(end.acc_mps2.norm(), 1e-9) << name;
            ASSERT_LT(i + 1, legs.size()) << name;
            EXPECT_EQ(legs[i + 1].kind, GroundPath::LegKind::still) << name << " corner " << corner;
            EXPECT_GT(legs[i + 1].duration_s, 1.0) << name;
            EXPECT_FALSE(p.at(t + 0.5 * legs[i + 1].duration_s).moving) << name;
            ++corner;
        }
        EXPECT_EQ(corner, e->vertices_m.size()) << name;
        const TruePose start = p.at(0.0), finish = p.at(p.duration_s());
        if (e->closed) {
            EXPECT_LT((finish.pos_m - start.pos_m).norm(), 1e-9) << name;
            EXPECT_NEAR(std::remainder(yaw_of(finish.q_body_to_enu) - yaw_of(start.q_body_to_enu), 2 * std::numbers::pi),
                        0.0, 1e-9)
                << name;
        } else {
            EXPECT_LT((finish.pos_m.head<2>() - e->vertices_m.back()).norm(), 1e-9) << name;
        }
    }
}

TEST(Experiments, BoardHeadsAlongEachLegAtWalkingPace) {
    for (const char* name : {"spiral", "squares"}) {
        const auto experiment = make_experiment(name);  // kept alive: p refers into it
        const GroundPath& p = ground(*experiment);
        double t = 0.0;
        for (const auto& leg : p.legs()) {
            if (leg.kind == GroundPath::LegKind::roll) {
                const TruePose mid = p.at(t + 0.5 * leg.duration_s);
                EXPECT_GT((mid.q_body_to_enu * Eigen::Vector3d::UnitX()).dot(mid.vel_mps.normalized()), 0.999999) << name;
                EXPECT_NEAR(mid.vel_mps.norm(), PushProfile{}.cruise_speed_mps, 1e-9) << name;
                EXPECT_TRUE(mid.moving);
            }
            t += leg.duration_s;
        }
    }
}

TEST(Experiments, DerivativesAreConsistentForEveryExperiment) {
    // Velocity is the derivative of position, acceleration of velocity, and the body rate that
    // of the attitude (central differences), for ground paths and calibration motions alike.
    const double h = 1e-5;
    for (const auto& name : all_experiment_names()) {
        const auto e = make_experiment(name);
        const Trajectory& tr = *e->trajectory;
        for (double t = 0.05; t < tr.duration_s(); t += 0.37) {
            const TruePose a = tr.at(t - h), b = tr.at(t), c = tr.at(t + h);
            EXPECT_LT(((c.pos_m - a.pos_m) / (2 * h) - b.vel_mps).norm(), 1e-4) << name << " t " << t;
            EXPECT_LT(((c.vel_mps - a.vel_mps) / (2 * h) - b.acc_mps2).norm(), 1e-3) << name << " t " << t;
            const Eigen::AngleAxisd d(a.q_body_to_enu.conjugate() * c.q_body_to_enu);  // body frame
            const Eigen::Vector3d rate = d.axis() * d.angle() / (2 * h);
            EXPECT_LT((rate - b.gyro_rads).norm(), 1e-3) << name << " t " << t;
        }
    }
}

TEST(Experiments, OpenGridPathsCarryOnFromTheirEnd) {
    const auto experiment = make_experiment("spiral");  // kept alive: p refers into it
    const GroundPath& p = ground(*experiment);
    // The second pass starts where the first ended, heading as the first pass ended.
    const TruePose end = p.at(p.duration_s()), again = p.at(p.duration_s() + 1.0);
    EXPECT_LT((end.pos_m - again.pos_m).norm(), 1e-9);
}

}  // namespace
}  // namespace reckon::sim
