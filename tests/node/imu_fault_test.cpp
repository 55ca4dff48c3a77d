#include "common/hw/hw_error.hpp"
#include "node/node_app.hpp"
#include "tests/node/node_test_util.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>

namespace reckon::node {
namespace {

using namespace std::chrono_literals;

// A sensor that answers `good` times and then stops, as a chip with a broken wire does.
class FailingImu final : public ImuSource {
public:
    explicit FailingImu(int good) : good_(good) {}
    std::error_code read(ImuSample& out) override {
        std::this_thread::sleep_for(2ms);
        if (served_ >= good_) return make_error_code(hw::Errc::nack);
        out = ImuSample{};
        out.t_s = 0.05 * served_++;
        out.acc_mps2 = {0, 0, 9.81};
        out.mag_uT = Eigen::Vector3d(0, 20, -40);
        return {};
    }
    std::string describe() const override { return "failing test IMU"; }
    nlohmann::json status() const override { return {{"last_error", served_ >= good_ ? "NACK" : ""}}; }

private:
    const int good_;
    std::atomic<int> served_{0};
};

TEST(NodeImuFault, ASensorThatStopsAnsweringIsReportedNotReplacedByZeros) {
    boost::asio::io_context io;
    NodeConfig c;
    const testing::TempDir dir("reckon-fault");
    c.log_dir = dir.path();
    c.key = testing::write_key_file(dir / "key.json", 1);
    c.http = {"127.0.0.1", 0};
    c.air = {"127.0.0.1", 9};  // nobody listens: the fixes go nowhere, which is fine here
    NodeApp app(io, c, std::make_unique<FailingImu>(30));
    app.start();
    boost::asio::steady_timer timer(io, 400ms);
    timer.async_wait([&](const boost::system::error_code&) {
        app.stop();
        io.stop();
    });
    io.run();
    const nlohmann::json s = app.status();
    EXPECT_EQ(s.at("samples").get<int>(), 30) << s.dump();
    EXPECT_FALSE(s.at("imu_ok").get<bool>()) << s.dump();
    EXPECT_GT(s.at("imu_errors").get<int>(), 0) << s.dump();
    EXPECT_EQ(s.at("imu_last_error").get<std::string>(), hw::make_error_code(hw::Errc::nack).message()) << s.dump();
    // The last good sample's time is where the node stopped: no made-up samples after it.
    EXPECT_NEAR(s.at("t_s").get<double>(), 0.05 * 29, 1e-9) << s.dump();
}

}  // namespace
}  // namespace reckon::node
