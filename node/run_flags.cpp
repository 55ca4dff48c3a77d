#include "node/run_flags.hpp"

#include "common/config/config_error.hpp"

namespace reckon::node {
// The device flags shared by run, calibrate and probe (each maps to the config key of the same
// meaning, see node_config.hpp).
void add_imu_flags(CLI::App* cmd, RunFlags& f) {
    cmd->add_option("--imu", f.imu, "IMU: sim:<experiment> (an emulated MPU-9250 fed by the simulator) or mpu9250 (config: imu)");
    cmd->add_option("--i2c", f.i2c, "the MPU-9250's I2C bus (config: i2c; default /dev/i2c-1)");
    cmd->add_option("--gpiochip", f.gpiochip, "GPIO chip of the INT, RESET and DIO0 lines (config: gpiochip; default gpiochip0)");
    cmd->add_option("--imu-int", f.imu_int, "MPU INT line offset: data ready by interrupt instead of polling (config: imu_int)");
    cmd->add_option("--rate", f.rate_hz, "IMU sample rate in Hz, 1000/N from 20 to 1000 (config: rate_hz; default 20)");
    cmd->add_option("--seed", f.seed, "simulated IMU noise seed (config: seed; default 1)");
    cmd->add_option("--sim-mag-disturbance", f.sim_mag_disturbance,
                    "emulated IMU: START_S,END_S[,FIELD_uT] adds FIELD_uT (default 100) along body x to the simulated "
                    "field from START_S to END_S of the run, a magnet beside the sensor (config: sim_mag_disturbance)");
}

void add_radio_flags(CLI::App* cmd, RunFlags& f) {
    cmd->add_option("--radio", f.radio, "LoRa radio: emulated (an SX1276 on the virtual air) or sx127x (config: radio)");
    cmd->add_option("--spi", f.spi, "the SX127x's spidev (config: spi; default /dev/spidev0.0)");
    cmd->add_option("--reset", f.reset, "SX127x RESET line offset (config: radio_reset; default 22)");
    cmd->add_option("--dio0", f.dio0, "SX127x DIO0 line offset (config: radio_dio0; default 25)");
    cmd->add_option("--frequency", f.frequency_hz, "LoRa channel in Hz (config: frequency_hz; default 868100000)");
    cmd->add_option("--sf", f.sf, "spreading factor 7..12 (config: spreading_factor; default 7)");
    cmd->add_option("--bw", f.bandwidth_hz, "bandwidth in Hz (config: bandwidth_hz; default 125000)");
    cmd->add_option("--cr", f.cr, "coding rate denominator 5..8 for 4/5..4/8 (config: coding_rate; default 5)");
    cmd->add_option("--tx-power", f.tx_power, "output power on PA_BOOST, 2..20 dBm (config: tx_power_dbm; default 14)");
    cmd->add_option("--sync-word", f.sync_word, "sync word, 0x12 private or 0x34 LoRaWAN (config: sync_word; default 0x12)");
}

void merge_devices(const CLI::App& cmd, const RunFlags& f, NodeConfig& c) {
    if (cmd.count("--imu")) c.imu = f.imu;
    if (cmd.count("--i2c")) c.i2c = f.i2c;
    if (cmd.count("--gpiochip")) c.gpiochip = f.gpiochip;
    if (cmd.count("--imu-int")) c.imu_int = f.imu_int;
    if (cmd.count("--rate")) c.rate_hz = f.rate_hz;
    if (cmd.count("--seed")) c.seed = f.seed;
    if (cmd.count("--sim-mag-disturbance")) c.sim_mag_disturbance = f.sim_mag_disturbance;
    if (cmd.get_option_no_throw("--radio") == nullptr) return;
    if (cmd.count("--radio")) c.radio = f.radio;
    if (cmd.count("--spi")) c.spi = f.spi;
    if (cmd.count("--reset")) c.radio_reset = f.reset;
    if (cmd.count("--dio0")) c.radio_dio0 = f.dio0;
    if (cmd.count("--frequency")) c.lora.frequency_hz = f.frequency_hz;
    if (cmd.count("--sf")) c.lora.spreading_factor = f.sf;
    if (cmd.count("--bw")) c.lora.bandwidth_hz = f.bandwidth_hz;
    if (cmd.count("--cr")) c.lora.coding_rate_denominator = f.cr;
    if (cmd.count("--tx-power")) c.lora.tx_power_dbm = f.tx_power;
    if (cmd.count("--sync-word")) c.lora.sync_word = f.sync_word;
}

NodeConfig merge_run_flags(const CLI::App& run, const RunFlags& f) {
    NodeConfig c;
    if (run.count("--config")) c = load_node_config(f.config, c);
    if (run.count("--node-id")) {
        if (f.node_id < 1 || f.node_id > 65535) throw ConfigError("--node-id must be 1..65535");
        c.node_id = static_cast<std::uint16_t>(f.node_id);
        c.node_id_given = true;
    }
    if (run.count("--air")) c.air = host_port_flag(f.air, "--air");
    if (run.count("--http")) c.http = host_port_flag(f.http, "--http");
    merge_devices(run, f, c);
    if (run.count("--token")) c.token = f.token;
    if (run.count("--fix-rate")) c.fix_rate_hz = f.fix_rate_hz;
    if (run.count("--log-dir")) c.log_dir = f.log_dir;
    if (run.count("--algorithm")) c.algorithm = f.algorithm;
    if (run.count("--nav")) c.nav = f.nav;
    if (run.count("--vehicle")) c.vehicle = f.vehicle;
    if (run.count("--mounting")) c.mounting = f.mounting;
    if (run.count("--calibration")) c.calibration = f.calibration;
    if (run.count("--no-mag")) c.use_mag = false;
    if (run.count("--key")) c.key = f.key;
    if (run.count("--state-dir")) c.state_dir = f.state_dir;
    if (run.count("--region")) c.region = f.region;
    if (run.count("--status-interval")) c.status_interval_s = f.status_interval_s;
    if (run.count("--queue-limit")) {
        if (f.queue_limit < 1) throw ConfigError("--queue-limit must be at least 1 fix, got " + std::to_string(f.queue_limit));
        c.queue_limit = static_cast<std::uint64_t>(f.queue_limit);
    }
    if (run.count("--max-connections")) {
        if (f.max_connections < 1) {
            throw ConfigError("--max-connections must be at least 1, got " + std::to_string(f.max_connections));
        }
        c.max_connections = static_cast<std::uint64_t>(f.max_connections);
    }
    validate(c);
    return c;
}

void add_run_flags(CLI::App* run, RunFlags& f) {
    run->add_option("--config", f.config, "JSON config file; flags override its keys")->check(CLI::ExistingFile);
    run->add_option("--air", f.air, "the gateway's virtual-air UDP endpoint HOST:PORT, for the emulated radio (config: air)");
    add_imu_flags(run, f);
    add_radio_flags(run, f);
    run->add_option("--node-id", f.node_id, "node id 1..65535 (config: node_id)");
    run->add_option("--http", f.http, "HTTP trigger API HOST:PORT, port 0 = any free (config: http)");
    run->add_option("--token", f.token, "Bearer token for POST /api/record/* (config: token)");
    run->add_option("--fix-rate", f.fix_rate_hz, "fixes sent per second (config: fix_rate_hz; default 1)");
    run->add_option("--log-dir", f.log_dir, "directory for raw recordings (config: log_dir; default .)");
    run->add_option("--algorithm", f.algorithm,
                    "orientation estimator (config: algorithm; default: tilt on a board with the magnetometer, else " +
                        std::string(kDefaultEstimator) + ")");
    run->add_option("--nav", f.nav, "navigation pipeline: strapdown or thesis (config: nav; default strapdown)");
    run->add_option("--vehicle", f.vehicle, "board, foot or free (config: vehicle; default board)");
    run->add_option("--mounting", f.mounting, "sensor-to-vehicle ROLL,PITCH,YAW in degrees (config: mounting; default 0,0,0)");
    run->add_option("--calibration", f.calibration, "calibration JSON to apply (config: calibration)");
    run->add_flag("--no-mag", f.no_mag, "ignore the magnetometer: IMU-only estimator (config: use_mag false)");
    run->add_option("--key", f.key, "the node's key file from `reckon-gateway keygen`, mode 0600; required (config: key)");
    run->add_option("--state-dir", f.state_dir,
                    "directory of the frame counters and the store-and-forward fix journal (config: state_dir; default: the log dir)");
    run->add_option("--region", f.region, "duty-cycle rules: eu868 (1 % of any hour), us915 (400 ms dwell) or none (config: region; default eu868)");
    run->add_option("--status-interval", f.status_interval_s, "seconds between status frames, 1..86400 (config: status_interval_s; default 30)");
    run->add_option("--queue-limit", f.queue_limit, "fixes kept at most for store-and-forward; the oldest go first (config: queue_limit; default 100000)");
    run->add_option("--max-connections", f.max_connections,
                    "HTTP connections open at once; more are closed at accept (config: max_connections; default 256)");
}

}  // namespace reckon::node
