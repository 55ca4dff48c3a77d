#include "common/config/config_error.hpp"
#include "gateway/gateway_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

namespace reckon::gateway {
namespace {

std::filesystem::path write_temp(const std::string& text) {
    std::random_device rd;
    const auto file = std::filesystem::temp_directory_path() / ("reckon-gw-cfg-" + std::to_string(rd()) + ".json");
    std::ofstream(file) << text;
    return file;
}

std::string error_of(const std::string& text) {
    const auto file = write_temp(text);
    std::string what;
    try {
        GatewayConfig c = load_gateway_config(file, GatewayConfig{});
        c.web = RECKON_SOURCE_DIR "/web";
        validate(c);
    } catch (const ConfigError& e) {
        what = e.what();
    }
    std::filesystem::remove(file);
    return what;
}

TEST(GatewayConfig, TheRaspberryPiExampleReadsEveryRadioKey) {
    const GatewayConfig c = load_gateway_config(std::filesystem::path(RECKON_SOURCE_DIR) / "deploy/pi/gateway.json", {});
    EXPECT_EQ(c.radio, "sx127x");
    EXPECT_EQ(c.spi, "/dev/spidev0.0");
    EXPECT_EQ(c.gpiochip, "gpiochip0");
    EXPECT_EQ(c.radio_reset, 22);
    EXPECT_EQ(c.radio_dio0, 25);
    EXPECT_EQ(c.lora.frequency_hz, 868.1e6);
    EXPECT_EQ(c.lora.spreading_factor, 7);
    EXPECT_EQ(c.lora.sync_word, 0x12);
    EXPECT_EQ(c.keys, "/etc/reckon/keys");
    // The Pi's paths do not exist here; with local ones the rest of the example validates.
    GatewayConfig local = c;
    local.web = RECKON_SOURCE_DIR "/web";
    local.keys = RECKON_SOURCE_DIR "/web";  // any directory: validate only checks that it is one
    EXPECT_NO_THROW(validate(local));
}

TEST(GatewayConfig, BadRadioValuesNameTheirFlagAndKey) {
    EXPECT_EQ(error_of(R"({"radio": "emulated"})"), "");
    EXPECT_NE(error_of(R"({"radio": "rfm69"})").find("--radio (radio)"), std::string::npos);
    EXPECT_NE(error_of(R"({"spreading_factor": 6})").find("--sf (spreading_factor)"), std::string::npos);
    EXPECT_NE(error_of(R"({"radio_dio0": -1})").find("radio_dio0"), std::string::npos);
    EXPECT_NE(error_of(R"({"bandwidth_hz": "wide"})").find("'bandwidth_hz'"), std::string::npos);
    EXPECT_NE(error_of(R"({"sync": 18})").find("unknown key 'sync'"), std::string::npos);
}

TEST(GatewayConfig, WebSocketBoundsReadTheirKeysAndRefuseOutOfRange) {
    EXPECT_EQ(GatewayConfig{}.max_ws_clients, 64);
    EXPECT_EQ(GatewayConfig{}.ws_idle_timeout_s, 60);
    const auto file = write_temp(R"({"max_ws_clients": 5, "ws_idle_timeout_s": 30})");
    const GatewayConfig c = load_gateway_config(file, GatewayConfig{});
    std::filesystem::remove(file);
    EXPECT_EQ(c.max_ws_clients, 5);
    EXPECT_EQ(c.ws_idle_timeout_s, 30);
    EXPECT_NE(error_of(R"({"max_ws_clients": 0})").find("'max_ws_clients' must be 1..100000"), std::string::npos);
    EXPECT_NE(error_of(R"({"ws_idle_timeout_s": 1})").find("'ws_idle_timeout_s' must be 2..86400"), std::string::npos);
    EXPECT_NE(error_of(R"({"max_ws_clients": "many"})").find("'max_ws_clients'"), std::string::npos);
}

TEST(GatewayConfig, KeysNamesADirectory) {
    const auto file = write_temp(R"({"keys": "/etc"})");
    const GatewayConfig c = load_gateway_config(file, GatewayConfig{});
    std::filesystem::remove(file);
    EXPECT_EQ(c.keys, "/etc");
    EXPECT_TRUE(GatewayConfig{}.keys.empty());  // default: none
    EXPECT_NE(error_of(R"({"keys": "/no/such/reckon/keys"})").find("--keys (keys)"), std::string::npos);
    EXPECT_NE(error_of(R"({"keys": 5})").find("'keys'"), std::string::npos);
}

TEST(GatewayConfig, MaxConnectionsBoundsTheListener) {
    EXPECT_EQ(GatewayConfig{}.max_connections, 256);
    const auto file = write_temp(R"({"max_connections": 8})");
    const GatewayConfig c = load_gateway_config(file, GatewayConfig{});
    std::filesystem::remove(file);
    EXPECT_EQ(c.max_connections, 8);
    EXPECT_NE(error_of(R"({"max_connections": 0})").find("'max_connections'"), std::string::npos);
    EXPECT_NE(error_of(R"({"max_connections": 1e9})").find("'max_connections'"), std::string::npos);
    EXPECT_NE(error_of(R"({"max_connections": "many"})").find("'max_connections'"), std::string::npos);
}

}  // namespace
}  // namespace reckon::gateway
