#include "common/config/config_error.hpp"
#include "node/mpu9250_source.hpp"
#include "node/node_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

namespace reckon::node {
namespace {

class NodeConfigTest : public ::testing::Test {
protected:
    void SetUp() override {
        std::random_device rd;
        file_ = std::filesystem::temp_directory_path() / ("reckon-node-cfg-" + std::to_string(rd()) + ".json");
    }
    void TearDown() override { std::filesystem::remove(file_); }
    std::filesystem::path write(const std::string& text) {
        std::ofstream(file_) << text;
        return file_;
    }
    std::string error_of(const std::string& text) {
        try {
            validate(load_node_config(write(text), NodeConfig{}));
        } catch (const ConfigError& e) {
            return e.what();
        }
        return "";
    }
    std::filesystem::path file_;
};

TEST_F(NodeConfigTest, ReadsEveryKey) {
    const NodeConfig c = load_node_config(write(R"({"node_id": 7, "air": "127.0.0.1:1800", "imu": "sim:triangle-16",
        "http": "0.0.0.0:9000", "token": "t", "rate_hz": 100, "fix_rate_hz": 2, "log_dir": "/tmp/x", "seed": 3,
        "algorithm": "madgwick", "nav": "thesis", "vehicle": "free", "mounting": "0,180,90",
        "calibration": "/tmp/cal.json", "use_mag": false})"), NodeConfig{});
    EXPECT_EQ(c.node_id, 7);
    EXPECT_EQ(c.air.port, 1800);
    EXPECT_EQ(c.imu, "sim:triangle-16");
    EXPECT_EQ(c.http.host, "0.0.0.0");
    EXPECT_EQ(c.token, "t");
    EXPECT_EQ(c.rate_hz, 100);
    EXPECT_EQ(c.fix_rate_hz, 2);
    EXPECT_EQ(c.log_dir, "/tmp/x");
    EXPECT_EQ(c.seed, 3u);
    EXPECT_EQ(c.algorithm, "madgwick");
    EXPECT_EQ(c.nav, "thesis");
    EXPECT_EQ(c.vehicle, "free");
    EXPECT_EQ(c.mounting, "0,180,90");
    EXPECT_EQ(c.calibration, "/tmp/cal.json");
    EXPECT_FALSE(c.use_mag);
    EXPECT_NO_THROW(validate(c));
}

TEST_F(NodeConfigTest, ReadsTheDeviceAndRadioKeys) {
    const NodeConfig c = load_node_config(write(R"({"imu": "mpu9250", "i2c": "/dev/i2c-3", "gpiochip": "gpiochip4",
        "imu_int": 17, "radio": "sx127x", "spi": "/dev/spidev0.1", "radio_reset": 5, "radio_dio0": 6,
        "frequency_hz": 915e6, "spreading_factor": 9, "bandwidth_hz": 250000, "coding_rate": 6,
        "tx_power_dbm": 17, "sync_word": 52})"), NodeConfig{});
    EXPECT_EQ(c.imu, "mpu9250");
    EXPECT_EQ(c.i2c, "/dev/i2c-3");
    EXPECT_EQ(c.gpiochip, "gpiochip4");
    EXPECT_EQ(c.imu_int, 17);
    EXPECT_EQ(c.radio, "sx127x");
    EXPECT_EQ(c.spi, "/dev/spidev0.1");
    EXPECT_EQ(c.radio_reset, 5);
    EXPECT_EQ(c.radio_dio0, 6);
    EXPECT_EQ(c.lora.frequency_hz, 915e6);
    EXPECT_EQ(c.lora.spreading_factor, 9);
    EXPECT_EQ(c.lora.bandwidth_hz, 250000);
    EXPECT_EQ(c.lora.coding_rate_denominator, 6);
    EXPECT_EQ(c.lora.tx_power_dbm, 17);
    EXPECT_EQ(c.lora.sync_word, 0x34);
    EXPECT_NO_THROW(validate(c));
}

TEST_F(NodeConfigTest, TheRaspberryPiExampleIsAValidConfig) {
    const NodeConfig c = load_node_config(std::filesystem::path(RECKON_SOURCE_DIR) / "deploy/pi/node.json", NodeConfig{});
    EXPECT_NO_THROW(validate(c));
    EXPECT_EQ(c.imu, "mpu9250");
    EXPECT_EQ(c.radio, "sx127x");
    EXPECT_EQ(c.lora.sync_word, 0x12);
    EXPECT_EQ(c.key, "/etc/reckon/node-1.key.json");
    EXPECT_EQ(c.state_dir, "/var/lib/reckon");
    EXPECT_EQ(c.region, "eu868");
}

TEST_F(NodeConfigTest, BadDeviceAndRadioValuesNameTheirFlagAndKey) {
    EXPECT_NE(error_of(R"({"radio": "wifi"})").find("--radio (radio)"), std::string::npos);
    EXPECT_NE(error_of(R"({"imu": "bmi160"})").find("--imu (imu)"), std::string::npos);
    EXPECT_NE(error_of(R"({"spreading_factor": 13})").find("--sf (spreading_factor)"), std::string::npos);
    EXPECT_NE(error_of(R"({"bandwidth_hz": 100000})").find("--bw (bandwidth_hz)"), std::string::npos);
    EXPECT_NE(error_of(R"({"frequency_hz": 2.4e9})").find("--frequency (frequency_hz)"), std::string::npos);
    EXPECT_NE(error_of(R"({"coding_rate": 9})").find("--cr (coding_rate)"), std::string::npos);
    EXPECT_NE(error_of(R"({"tx_power_dbm": 30})").find("--tx-power (tx_power_dbm)"), std::string::npos);
    EXPECT_NE(error_of(R"({"rate_hz": 30})").find("1000/N"), std::string::npos);
    EXPECT_NE(error_of(R"({"imu_int": -5})").find("--imu-int"), std::string::npos);
    EXPECT_NE(error_of(R"({"spi": 3})").find("'spi'"), std::string::npos);
}

TEST_F(NodeConfigTest, BadValuesNameTheirKey) {
    EXPECT_NE(error_of(R"({"rate_hz": "fast"})").find("'rate_hz'"), std::string::npos);
    EXPECT_NE(error_of(R"({"rate_hz": 5})").find("rate_hz"), std::string::npos);
    EXPECT_NE(error_of(R"({"rate_hz": 2000})").find("--rate"), std::string::npos);
    EXPECT_NE(error_of(R"({"fix_rate_hz": 0})").find("fix_rate_hz"), std::string::npos);
    EXPECT_NE(error_of(R"({"node_id": 0})").find("node_id"), std::string::npos);
    EXPECT_NE(error_of(R"({"node_id": 1.5})").find("node_id"), std::string::npos);
    EXPECT_NE(error_of(R"({"air": "nowhere"})").find("'air'"), std::string::npos);
    EXPECT_NE(error_of(R"({"imu": "mpu:/dev/i2c-1"})").find("--imu"), std::string::npos);
    EXPECT_NE(error_of(R"({"imu": "sim:circle-4"})").find("circle-4"), std::string::npos);
    EXPECT_NE(error_of(R"({"algorithm": "kalman9000"})").find("kalman9000"), std::string::npos);
    EXPECT_NE(error_of(R"({"rat_hz": 20})").find("unknown key 'rat_hz'"), std::string::npos);
    EXPECT_NE(error_of(R"({"seed": -1})").find("seed"), std::string::npos);
    EXPECT_NE(error_of("{ not json").find("not valid JSON"), std::string::npos);
    EXPECT_NE(error_of(R"({"nav": "inertial"})").find("--nav (nav)"), std::string::npos);
    EXPECT_NE(error_of(R"({"vehicle": "car"})").find("--vehicle (vehicle)"), std::string::npos);
    EXPECT_NE(error_of(R"({"mounting": "0,90"})").find("--mounting (mounting)"), std::string::npos);
    EXPECT_NE(error_of(R"({"use_mag": "no"})").find("'use_mag'"), std::string::npos);
    EXPECT_NE(error_of(R"({"algorithm": "famc", "use_mag": false})").find("needs the magnetometer"), std::string::npos);
    EXPECT_EQ(error_of("{}"), "");
}

TEST_F(NodeConfigTest, SimMagDisturbanceIsAWindowOfTheEmulatedField) {
    const NodeConfig c = load_node_config(write(R"({"sim_mag_disturbance": "8,20,-150"})"), NodeConfig{});
    EXPECT_EQ(c.sim_mag_disturbance, "8,20,-150");
    EXPECT_NO_THROW(validate(c));
    EXPECT_EQ(parse_sim_mag_disturbance("8,20,-150"), (SimMagDisturbance{8.0, 20.0, -150.0}));
    EXPECT_EQ(parse_sim_mag_disturbance("0,2.5"), (SimMagDisturbance{0.0, 2.5, 100.0}));
    for (const char* bad : {"", "8", "8,", "20,8", "8,8", "-1,5", "8,20,5000", "8,20,1,2", "8,nan", "a,b", "8 ,20", "8,20,"}) {
        EXPECT_FALSE(parse_sim_mag_disturbance(bad).has_value()) << bad;
    }
    EXPECT_NE(error_of(R"({"sim_mag_disturbance": "20,8"})").find("--sim-mag-disturbance (sim_mag_disturbance)"),
              std::string::npos);
    EXPECT_NE(error_of(R"({"imu": "mpu9250", "sim_mag_disturbance": "8,20"})").find("needs an emulated IMU"),
              std::string::npos);
}

TEST_F(NodeConfigTest, DefaultsToTheBestNavigationEstimatorAndTheStrapdownPipeline) {
    NodeConfig c;
    EXPECT_TRUE(c.algorithm.empty()) << "unset: the vehicle's default";
    EXPECT_EQ(effective_algorithm(c), "tilt");  // a board with its magnetometer
    EXPECT_EQ(c.nav, "strapdown");
    EXPECT_EQ(c.vehicle, "board");
    EXPECT_TRUE(c.use_mag);
    EXPECT_NO_THROW(validate(c));
    c.use_mag = false;
    EXPECT_EQ(effective_algorithm(c), "madgwick");
    EXPECT_NO_THROW(validate(c));
    c.use_mag = true;
    c.vehicle = "foot";
    EXPECT_EQ(effective_algorithm(c), "madgwick");
    c.vehicle = "free";
    EXPECT_EQ(effective_algorithm(c), "madgwick");
    c.algorithm = "ekf";  // named: kept
    EXPECT_EQ(effective_algorithm(c), "ekf");
}

TEST_F(NodeConfigTest, ReadsTheWireV1Keys) {
    const NodeConfig c = load_node_config(write(R"({"node_id": 7, "key": "/etc/reckon/node-7.json",
        "state_dir": "/var/lib/reckon", "region": "none", "status_interval_s": 5, "queue_limit": 2000})"), NodeConfig{});
    EXPECT_EQ(c.key, "/etc/reckon/node-7.json");
    EXPECT_EQ(c.effective_state_dir(), "/var/lib/reckon");
    EXPECT_EQ(c.region, "none");
    EXPECT_EQ(c.status_interval_s, 5.0);
    EXPECT_EQ(c.queue_limit, 2000u);
    EXPECT_TRUE(c.node_id_given) << "an explicit node_id must match the key file's";
    EXPECT_NO_THROW(validate(c));
    EXPECT_FALSE(load_node_config(write("{}"), NodeConfig{}).node_id_given);
    EXPECT_EQ(load_node_config(write(R"({"log_dir": "/logs"})"), NodeConfig{}).effective_state_dir(), "/logs");
}

TEST_F(NodeConfigTest, BadWireV1ValuesNameTheirKey) {
    EXPECT_NE(error_of(R"({"region": "eu433"})").find("--region (region)"), std::string::npos);
    EXPECT_NE(error_of(R"({"region": 868})").find("'region'"), std::string::npos);
    EXPECT_NE(error_of(R"({"region": "us915", "spreading_factor": 11})").find("dwell"), std::string::npos);
    EXPECT_EQ(error_of(R"({"region": "us915", "spreading_factor": 7})"), "");
    EXPECT_NE(error_of(R"({"status_interval_s": 0.5})").find("--status-interval (status_interval_s)"), std::string::npos);
    EXPECT_NE(error_of(R"({"status_interval_s": "often"})").find("'status_interval_s'"), std::string::npos);
    EXPECT_NE(error_of(R"({"queue_limit": 0})").find("'queue_limit'"), std::string::npos);
    EXPECT_NE(error_of(R"({"queue_limit": 1.5})").find("'queue_limit'"), std::string::npos);
    EXPECT_NE(error_of(R"({"queue_limit": 99999999})").find("--queue-limit (queue_limit)"), std::string::npos);
    EXPECT_NE(error_of(R"({"key": 7})").find("'key'"), std::string::npos);
    EXPECT_NE(error_of(R"({"state_dir": true})").find("'state_dir'"), std::string::npos);
}

TEST_F(NodeConfigTest, MaxConnectionsBoundsTheHttpServer) {
    EXPECT_EQ(NodeConfig{}.max_connections, 256u);
    EXPECT_EQ(load_node_config(write(R"({"max_connections": 4})"), NodeConfig{}).max_connections, 4u);
    EXPECT_NE(error_of(R"({"max_connections": 0})").find("'max_connections'"), std::string::npos);
    EXPECT_NE(error_of(R"({"max_connections": 1.5})").find("'max_connections'"), std::string::npos);
    EXPECT_NE(error_of(R"({"max_connections": 99999999})").find("--max-connections (max_connections)"), std::string::npos);
}

TEST_F(NodeConfigTest, HostileTextIsAConfigErrorNamingTheSourceAndKey) {
    // Each of these once escaped as nlohmann's own exception, or was silently taken.
    const auto parse_error = [](const std::string& text) -> std::string {
        try {
            parse_node_config(text, "config file n.json", NodeConfig{});
        } catch (const ConfigError& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(parse_error(R"({"rate_hz": 1e400})").find("config file n.json: a number is out of range"), std::string::npos);
    EXPECT_NE(parse_error(R"({"node_id": 3, "node_id": 4})").find("key 'node_id' appears twice"), std::string::npos);
    EXPECT_NE(parse_error(std::string(100000, '[') + std::string(100000, ']')).find("nested deeper than"), std::string::npos);
    EXPECT_NE(parse_error("{\"token\": \"\xff\"}").find("not valid JSON"), std::string::npos);
    EXPECT_NE(parse_error(R"({"radio_dio0": 4294967321})").find("'radio_dio0' must be an integer in"), std::string::npos);
    EXPECT_NE(parse_error(R"({"seed": 18446744073709551615})").find("'seed'"), std::string::npos);
    EXPECT_NE(parse_error(R"({"key": "k.json\u0000x"})").find("'key' must be a string without NUL"), std::string::npos);
    const std::string long_key = parse_error("{\"" + std::string(100000, 'k') + "\": 1}");
    EXPECT_NE(long_key.find("unknown key 'kkkk"), std::string::npos);
    EXPECT_LT(long_key.size(), 200u);
    EXPECT_EQ(parse_error(R"({"node_id": 3})"), "");
}

TEST_F(NodeConfigTest, AFileLargerThanAConfigIsRefusedUnread) {
    std::string text = "{\"token\": \"" + std::string(kMaxNodeConfigFileBytes, 'a') + "\"}";
    EXPECT_NE(error_of(text).find("larger than"), std::string::npos);
    EXPECT_NE(error_of(text).find(file_.string()), std::string::npos);
}

TEST_F(NodeConfigTest, MissingFileIsAnError) {
    EXPECT_THROW(load_node_config("/nonexistent/reckon.json", NodeConfig{}), ConfigError);
}

}  // namespace
}  // namespace reckon::node
