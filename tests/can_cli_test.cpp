// End-to-end: `handrig sim` into a log / over UDP, `handrig can-decode` out of it, and
// `handrig can-capacity`, through the real binary.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

// HANDRIG_BIN from the environment, else the binary this test was built against.
std::string Bin() {
  const char* bin = std::getenv("HANDRIG_BIN");
  return bin && *bin ? bin : HANDRIG_DEFAULT_BIN;
}

class CanCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("handrig-cli-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // Runs `handrig ARGS`; returns the exit code, stdout and stderr land in out_ / err_.
  int Run(const std::string& args) {
    const std::string cmd = Bin() + " " + args + " > " + Path("stdout") + " 2> " + Path("stderr");
    const int status = std::system(cmd.c_str());
    out_ = Read(Path("stdout"));
    err_ = Read(Path("stderr"));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  static std::string Read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static nlohmann::json Json(const std::string& path) { return nlohmann::json::parse(Read(path)); }
  size_t Entries() const { return std::distance(fs::directory_iterator(dir_), fs::directory_iterator()); }

  fs::path dir_;
  std::string out_, err_;
};

void ExpectStatsEqual(const nlohmann::json& expected, const nlohmann::json& got, bool timed) {
  for (const char* key : {"frames", "sync_frames", "data_frames", "lost", "duplicated", "reordered", "late",
                          "malformed", "unknown_ids", "samples", "malformed_by_problem"}) {
    EXPECT_EQ(expected[key], got[key]) << key;
  }
  for (const auto& [id, want] : expected["sensors"].items()) {
    EXPECT_EQ(want["samples"], got["sensors"][id]["samples"]) << "sensor " << id;
    EXPECT_EQ(want["missing"], got["sensors"][id]["missing"]) << "sensor " << id;
    if (timed) {
      EXPECT_EQ(want["silences"], got["sensors"][id]["silences"]) << "sensor " << id;
    }
  }
}

// Waits (up to 10 s) until a socket is bound to 127.0.0.1:port: /proc/net/udp lists it. A
// sanitized build on a loaded machine takes longer than a fixed 300 ms to get there, and
// can-decode installs its stop handlers before it opens its source.
bool UdpPortBound(int port) {
  char local[32];
  std::snprintf(local, sizeof local, "0100007F:%04X", port);
  for (int i = 0; i < 500; ++i) {
    std::ifstream table("/proc/net/udp");
    std::string line;
    while (std::getline(table, line)) {
      if (line.find(local) != std::string::npos) return true;
    }
    usleep(20000);
  }
  return false;
}

// `handrig can-decode udp:127.0.0.1:PORT --stats STATS` in a child process (stdout to /dev/null),
// once it has bound its port; -1 (and no child left) where it did not.
pid_t StartUdpDecoder(int port, const std::string& stats) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string source = "udp:127.0.0.1:" + std::to_string(port);
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    execl(Bin().c_str(), Bin().c_str(), "can-decode", source.c_str(), "--stats", stats.c_str(), (char*)nullptr);
    _exit(127);
  }
  if (pid > 0 && !UdpPortBound(port)) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    return -1;
  }
  return pid;
}

TEST_F(CanCli, SimToLogThenDecodeMatchesTruthAndInjectedFaults) {
  const std::string faults = "--loss 0.02 --duplicate 0.02 --reorder 0.02 --corrupt 0.02 --jitter-ms 2 "
                             "--dropout 5:0.4-0.9 --seed 7";
  ASSERT_EQ(Run("sim --to " + Path("x.log") + " --duration 1.5 --truth " + Path("truth.jsonl") + " --report " +
                Path("report.json") + " --start-time 1700000000 " + faults),
            0)
      << err_;
  ASSERT_TRUE(fs::exists(Path("x.log")));
  const std::string log = Read(Path("x.log"));
  EXPECT_EQ(log.substr(0, 14), "(1700000000.00");  // --start-time, plus up to 2 ms of jitter
  EXPECT_EQ(log.substr(19, 14), " can0 080#0000");
  ASSERT_EQ(Run("can-decode " + Path("x.log") + " --no-print --stats " + Path("stats.json") + " --samples " +
                Path("samples.jsonl")),
            0)
      << err_;
  const auto report = Json(Path("report.json"));
  const auto stats = Json(Path("stats.json"));
  ExpectStatsEqual(report["expected_stats"], stats, true);
  EXPECT_GT(stats["lost"].get<int>(), 0);
  EXPECT_EQ(stats["sensors"]["5"]["silences"], 1);
  EXPECT_EQ(stats["transport"]["bad_lines"], 0);

  // Every decoded sample equals the truth to within the protocol's resolution.
  std::map<std::pair<int, int>, nlohmann::json> truth;
  std::ifstream t(Path("truth.jsonl"));
  for (std::string line; std::getline(t, line);) {
    const auto j = nlohmann::json::parse(line);
    for (const auto& s : j["sensors"]) truth[{j["counter"].get<int>(), s["id"].get<int>()}] = s;
  }
  EXPECT_EQ(truth.size(), 360u * 16u);
  std::ifstream d(Path("samples.jsonl"));
  size_t n = 0;
  double worst_mm = 0, worst_deg = 0;
  for (std::string line; std::getline(d, line); ++n) {
    const auto s = nlohmann::json::parse(line);
    const auto& want = truth.at({s["counter"].get<int>(), s["sensor"].get<int>()});
    EXPECT_TRUE(want["sent"].get<bool>());
    for (int a = 0; a < 3; ++a) worst_mm = std::max(worst_mm, std::fabs(s["p"][a].get<double>() - want["p"][a].get<double>()));
    double dot = 0, norm = 0;
    for (int a = 0; a < 4; ++a) {
      dot += s["q"][a].get<double>() * want["q"][a].get<double>();
      norm += s["q"][a].get<double>() * s["q"][a].get<double>();
    }
    dot = std::fabs(dot) / std::sqrt(norm);
    worst_deg = std::max(worst_deg, 2 * std::atan2(std::sqrt(std::max(0.0, 1 - dot * dot)), dot) * 57.29577951308232);
  }
  EXPECT_EQ(n, stats["samples"].get<size_t>());
  EXPECT_LE(worst_mm, 0.026);
  EXPECT_LT(worst_deg, 0.05);

  // Printed like candump, in sensor terms.
  ASSERT_EQ(Run("can-decode " + Path("x.log")), 0);
  EXPECT_NE(out_.find(") S05 #00001 pos "), std::string::npos) << out_.substr(0, 300);
  EXPECT_EQ(static_cast<size_t>(std::count(out_.begin(), out_.end(), '\n')), n);
  EXPECT_NE(err_.find("lost "), std::string::npos) << err_;
}

TEST_F(CanCli, FdSimOverUdpWithSigtermWritesStats) {
  const int port = 20000 + ::getpid() % 20000;
  const std::string stats = Path("udp-stats.json");
  const pid_t decoder = StartUdpDecoder(port, stats);
  ASSERT_GE(decoder, 0) << "can-decode did not start or bind udp:127.0.0.1:" << port << " within 10 s";
  const int rc = Run("sim --to udp:127.0.0.1:" + std::to_string(port) + " --fd --duration 1 --report " +
                     Path("report.json") + " --loss 0.02 --duplicate 0.02 --reorder 0.02 --corrupt 0.02 --seed 3");
  usleep(300000);  // the last datagrams drain
  kill(decoder, SIGTERM);
  int status = 0;
  waitpid(decoder, &status, 0);
  ASSERT_EQ(rc, 0) << err_;
  ASSERT_TRUE(WIFEXITED(status)) << "can-decode did not exit on SIGTERM";
  EXPECT_EQ(WEXITSTATUS(status), 0);
  ASSERT_TRUE(fs::exists(stats));
  const auto got = Json(stats);
  ExpectStatsEqual(Json(Path("report.json"))["expected_stats"], got, /*timed=*/false);
  EXPECT_EQ(got["transport"]["bad_datagrams"], 0);
  EXPECT_GT(got["transport"]["datagrams"].get<int>(), 200);
}

// Told to stop while frames wait in its socket (it was descheduled: here SIGSTOP), can-decode
// decodes them before it exits: every frame the simulator sent is counted.
TEST_F(CanCli, StoppedDecoderDecodesWhatItsSocketHolds) {
  const int port = 20000 + (::getpid() + 7919) % 20000;
  const std::string stats = Path("held-stats.json");
  const pid_t decoder = StartUdpDecoder(port, stats);
  ASSERT_GE(decoder, 0) << "can-decode did not start or bind udp:127.0.0.1:" << port << " within 10 s";
  kill(decoder, SIGSTOP);
  const int rc = Run("sim --to udp:127.0.0.1:" + std::to_string(port) + " --fd --duration 0.25 --report " + Path("held.json"));
  kill(decoder, SIGTERM);  // pending until it runs again
  kill(decoder, SIGCONT);
  int status = 0;
  waitpid(decoder, &status, 0);
  ASSERT_EQ(rc, 0) << err_;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const auto got = Json(stats);
  const auto expect = Json(Path("held.json"))["expected_stats"];
  EXPECT_GT(expect["frames"].get<int>(), 50);
  EXPECT_EQ(got["frames"], expect["frames"]) << got.dump(1);
  EXPECT_EQ(got["samples"], expect["samples"]);
  EXPECT_EQ(got["lost"], 0);
}

TEST_F(CanCli, CapacityTableAndDbc) {
  ASSERT_EQ(Run("can-capacity --dbc " + Path("handrig.dbc")), 0) << err_;
  EXPECT_NE(out_.find("| classic CAN 1 Mbit/s | 32 | 21 | 10 | 5 | 2 |"), std::string::npos) << out_;
  EXPECT_NE(out_.find("| CAN FD 1/5 Mbit/s |"), std::string::npos);
  // docs/handrig.dbc is this output, checked in.
  EXPECT_EQ(Read(Path("handrig.dbc")), Read(std::string(HANDRIG_SOURCE_DIR) + "/docs/handrig.dbc"))
      << "docs/handrig.dbc is stale: handrig can-capacity --dbc docs/handrig.dbc";
  ASSERT_EQ(Run("can-capacity --max-load 0.5 --rates 100 --sensors 4"), 0);
  EXPECT_NE(out_.find("| 100 Hz |"), std::string::npos);
}

TEST_F(CanCli, GarbageLogIsCountedNotFatal) {
  std::ofstream(Path("junk.log")) << "(1.000000) can0 080#0100\nnot a frame\n(2.0) can0 12#00\n\x01\x02\x03\n"
                                  << "(3.000000) can0 7FF#DEAD\n(4.000000) can0 100#0100\n";
  ASSERT_EQ(Run("can-decode " + Path("junk.log") + " --stats " + Path("s.json")), 0) << err_;
  const auto s = Json(Path("s.json"));
  EXPECT_EQ(s["transport"]["bad_lines"], 3);
  EXPECT_EQ(s["unknown_ids"], 1);
  EXPECT_EQ(s["malformed"], 1);  // 0x100 with 2 bytes
  EXPECT_EQ(s["sync_frames"], 1);
  EXPECT_NE(err_.find("bad log lines"), std::string::npos);
}

TEST_F(CanCli, BadInputFailsClearlyAndLeavesNoFiles) {
  EXPECT_NE(Run("can-decode " + Path("missing.log")), 0);
  EXPECT_NE(err_.find("missing.log"), std::string::npos) << err_;
  EXPECT_NE(Run("sim --to " + Path("a.log") + " --rate 0"), 0);
  EXPECT_NE(err_.find("--rate"), std::string::npos) << err_;
  EXPECT_NE(Run("sim --to " + Path("a.log") + " --dropout 20:0-1"), 0);
  EXPECT_NE(err_.find("not in layout"), std::string::npos) << err_;
  EXPECT_NE(Run("sim --to " + Path("a.log") + " --motion juggle"), 0);
  EXPECT_NE(err_.find("juggle"), std::string::npos) << err_;
  EXPECT_NE(Run("sim --to " + Path("a.log") + " --layout " + Path("nope.json")), 0);
  EXPECT_NE(err_.find("nope.json"), std::string::npos) << err_;
  EXPECT_NE(Run("sim --to udp:127.0.0.1"), 0);
  EXPECT_NE(err_.find("udp:HOST:PORT"), std::string::npos) << err_;
  EXPECT_NE(Run("sim --to " + Path("a.log") + " --bitrate 2000000"), 0);
  EXPECT_NE(err_.find("--bitrate must be 10000..1000000"), std::string::npos) << err_;
  EXPECT_NE(Run("sim --to " + Path("a.log") + " --fd --data-bitrate 500000"), 0);
  EXPECT_NE(err_.find("--data-bitrate"), std::string::npos) << err_;
  EXPECT_NE(Run("sim --to " + Path("a.log") + " --fd --classic"), 0);
  EXPECT_NE(err_.find("excludes"), std::string::npos) << err_;
  fs::remove(Path("stdout"));
  fs::remove(Path("stderr"));
  EXPECT_EQ(Entries(), 0u) << "a failed command left a file behind";
}

// The bus a log stands for: its load in the report, a warning when it does not fit.
TEST_F(CanCli, SimSaysWhenTheLayoutDoesNotFitTheBus) {
  ASSERT_EQ(Run("sim --to " + Path("c.log") + " --duration 0.1 --report " + Path("c.json")), 0) << err_;
  EXPECT_NE(err_.find("16 sensors at 240 Hz need 105% of classic CAN 1 Mbit/s"), std::string::npos) << err_;
  EXPECT_NE(err_.find("fall behind"), std::string::npos) << err_;
  const auto classic = Json(Path("c.json"));
  EXPECT_EQ(classic["bus"], "classic CAN 1 Mbit/s");
  EXPECT_NEAR(classic["bus_load"].get<double>(), 1.055, 0.005);
  ASSERT_EQ(Run("sim --to " + Path("f.log") + " --fd --duration 0.1 --report " + Path("f.json")), 0) << err_;
  EXPECT_EQ(err_.find("need"), std::string::npos) << err_;
  const auto fd = Json(Path("f.json"));
  EXPECT_EQ(fd["bus"], "CAN FD 1/5 Mbit/s");
  EXPECT_NEAR(fd["bus_load"].get<double>(), 0.157, 0.002);
  // Slower bit rates stretch the log's frame spacing: 500 kbit/s with 6 sensors fits (81 %, warned).
  ASSERT_EQ(Run("sim --to " + Path("s.log") + " --layout wrist-and-tips --bitrate 500000 --duration 0.1"), 0) << err_;
  EXPECT_NE(err_.find("need 81% of classic CAN 500 kbit/s"), std::string::npos) << err_;
}

TEST_F(CanCli, LayoutFileDrivesTheSimulator) {
  std::ofstream(Path("glove.json")) << R"({"name": "two", "sensors": [
      {"id": 0, "joint": "wrist", "offset_mm": [0, 15, -30]},
      {"id": 9, "joint": "index-finger-phalanx-distal", "along_bone": 0.5, "offset_mm": [0, 6, 0]}]})";
  ASSERT_EQ(Run("sim --to " + Path("g.log") + " --layout " + Path("glove.json") + " --duration 0.5 --rate 120"), 0)
      << err_;
  ASSERT_EQ(Run("can-decode " + Path("g.log") + " --no-print --stats " + Path("s.json")), 0) << err_;
  const auto s = Json(Path("s.json"));
  EXPECT_EQ(s["sensors"]["0"]["samples"], 60);
  EXPECT_EQ(s["sensors"]["9"]["samples"], 60);
  EXPECT_EQ(s["samples"], 120);
}

}  // namespace
