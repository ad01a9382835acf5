// The CAN path on a Linux kernel with SocketCAN: User-Mode Linux (tests/uml/run_in_uml.sh) boots
// with vcan0 and the vxcan pair vxcan0/vxcan1; each test is one boot (3-8 s). ctest label `uml`.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/rig_test_model.h"
#include "tests/uml/uml_run.h"

namespace handrig::test {
namespace {

namespace fs = std::filesystem;

class CanUml : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("handrig-uml-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  // HANDRIG_KEEP_TEST_FILES=1 keeps the guest's logs, stats and captures for a look.
  void TearDown() override {
    if (!std::getenv("HANDRIG_KEEP_TEST_FILES")) fs::remove_all(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string Read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

std::vector<nlohmann::json> ReadLines(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) out.push_back(nlohmann::json::parse(line));
  return out;
}
nlohmann::json ReadJson(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

// Guest shell helpers: the handrig binary, and waiting until N raw sockets listen on vcan0.
std::string GuestPrelude() {
  return std::string("H=") + HANDRIG_BIN_PATH + "\n" +
         "unset HANDRIG_VALIDATION\n"
         "listeners() { grep -c '^ *vcan0 .* raw' /proc/net/can/rcvlist_all; }\n"
         "wait_listeners() { i=0; while [ \"$(listeners)\" -lt \"$1\" ]; do i=$((i+1)); "
         "[ $i -gt 300 ] && { echo \"no $1 listeners on vcan0\"; exit 3; }; sleep 0.05; done; }\n";
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST_F(CanUml, HarnessSaysWhyWhenUmlIsMissing) {
  ::setenv("HANDRIG_UML", "/nonexistent/linux.uml", 1);
  const UmlRun r = RunInUml("true", dir_);
  ::unsetenv("HANDRIG_UML");
  if (r.code == -1 && !r.unavailable.empty()) GTEST_SKIP() << r.unavailable;
  EXPECT_EQ(r.code, 125);
  EXPECT_NE(r.unavailable.find("no linux.uml"), std::string::npos) << r.output;
}

// The limit counts from the harness's start, the guest's boot included: 20 s, so that a guest
// booting slowly on a loaded machine (6 s was not always enough at a load of 10) still prints
// before it is killed.
TEST_F(CanUml, HarnessReturnsTheStatusAndKillsAHungGuest) {
  const UmlRun r = RunInUml("echo started; ip link show vcan0 | grep -c UP; sleep 600", dir_, 20);
  HANDRIG_SKIP_UNLESS_UML_RAN(r);
  EXPECT_EQ(r.code, 124) << r.output;
  EXPECT_NE(r.output.find("started\n1\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("timed out after 20 s"), std::string::npos) << r.output;
}

// tests/can_socketcan_test, which skips on a kernel without AF_CAN, run where it cannot skip.
TEST_F(CanUml, SocketCanTestsRunInTheKernel) {
  const UmlRun r = RunInUml(std::string("HANDRIG_VCAN=vcan0 HANDRIG_VXCAN=vxcan0,vxcan1 ") + HANDRIG_SOCKETCAN_TEST +
                                " --gtest_filter=-CanSocketCan.UnavailableKernelSaysSo",
                            dir_);
  HANDRIG_SKIP_UNLESS_UML_RAN(r);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(Count(r.output, "[  SKIPPED ]"), 0u) << r.output;
  EXPECT_NE(r.output.find("[  PASSED  ]"), std::string::npos) << r.output;
  EXPECT_GE(Count(r.output, "[       OK ] CanSocketCan."), 9u) << r.output;
}

// The simulator paced to the bus -> can-decode on the socket, and candump -L on the same bus
// decoded by handrig's log reader: nothing lost, the same samples. The default on a CAN FD
// interface (FD 1/5 Mbit/s, 16 sensors at 240 Hz) and classic 1 Mbit/s with 6 sensors; the
// classic default layout (107% of the bus) is refused.
TEST_F(CanUml, SimPacedToTheBusLosesNothingAndCandumpAgrees) {
  std::string script = GuestPrelude() +
                       "run() {\n"
                       "  candump -L -r 4000000 vcan0 > $1.candump.log & CD=$!\n"  // -r: its default buffer holds ~270 frames

                       "  $H -q can-decode can:vcan0 --no-print --samples $1.socket.jsonl --stats $1.socket.json & DEC=$!\n"
                       "  wait_listeners 2\n"
                       "  shift_name=$1; shift\n"
                       "  $H -q sim --to can:vcan0 --duration 1 --report $shift_name.report.json \"$@\" || exit 4\n"
                       "  sleep 0.3; kill -INT $DEC; wait $DEC || exit 5\n"
                       // candump writes a text line per frame through UML's trapped syscalls and can
                       // trail the bus on a loaded host (912 of 1,440 lines once): SIGINT only once its
                       // log has stopped growing, as the play test does.
                       "  a=-1; b=$(wc -c < $shift_name.candump.log); while [ $a != $b ]; do sleep 0.5; a=$b; b=$(wc -c < $shift_name.candump.log); done\n"
                       "  kill -INT $CD; wait $CD\n"
                       "  $H -q can-decode $shift_name.candump.log --no-print --samples $shift_name.log.jsonl "
                       "--stats $shift_name.log.json || exit 6\n"
                       "}\n"
                       "run fd\n"
                       "run classic --classic --layout wrist-and-tips\n"
                       "$H -q sim --to can:vcan0 --duration 0.1 --classic > refused.txt 2>&1; echo refused=$?\n";
  const UmlRun r = RunInUml(script, dir_, 90);
  HANDRIG_SKIP_UNLESS_UML_RAN(r);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("refused=1"), std::string::npos) << r.output;
  EXPECT_NE(Read(Path("refused.txt")).find("need 105% of classic CAN 1 Mbit/s"), std::string::npos)
      << Read(Path("refused.txt"));
  for (const std::string run : {"fd", "classic"}) {
    SCOPED_TRACE(run);
    const nlohmann::json report = ReadJson(Path(run + ".report.json"));
    const nlohmann::json socket = ReadJson(Path(run + ".socket.json"));
    const nlohmann::json log = ReadJson(Path(run + ".log.json"));
    EXPECT_EQ(report["fd"], run == "fd");
    EXPECT_LE(report["bus_load"].get<double>(), 0.7);
    const auto& expect = report["expected_stats"];
    EXPECT_EQ(socket["transport"]["kernel_drops"], 0) << socket.dump(1);
    EXPECT_EQ(socket["lost"], 0) << socket.dump(1);
    EXPECT_EQ(socket["frames"], expect["frames"]) << r.output << socket.dump(1);
    EXPECT_EQ(socket["samples"], expect["samples"]);
    EXPECT_EQ(log["frames"], expect["frames"]);
    EXPECT_EQ(log["lost"], 0);
    const auto a = ReadLines(Path(run + ".socket.jsonl"));
    const auto b = ReadLines(Path(run + ".log.jsonl"));
    ASSERT_EQ(a.size(), expect["samples"].get<size_t>());
    ASSERT_EQ(a.size(), b.size());
    size_t differ = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      for (const char* key : {"sensor", "counter", "sequence", "p", "q", "clamped", "fault", "out_of_order"}) {
        if (a[i][key] != b[i][key]) ++differ;
      }
      // candump -L prints the same kernel timestamp, to the microsecond.
      if (a[i]["arrival_ns"].get<int64_t>() / 1000 != b[i]["arrival_ns"].get<int64_t>() / 1000) ++differ;
    }
    EXPECT_EQ(differ, 0u);
  }
}

// `play --source can:vcan0` against `play --source udp:` in the same guest (the simulator's
// CAN FD frames either way): latency from the kernel's receive timestamp to the skinning fence,
// and a 0.5 s stall of the player (SIGSTOP) that may cost at most one stale sample.
TEST_F(CanUml, PlayOverSocketCanKeepsUpWithUdpAndAStallCostsOneStaleSample) {
  WriteTestModel(Path("model.glb"));
  const std::string script =
      GuestPrelude() +
      "play_run() {  # NAME SOURCE SINK STALL SIM-ARGS...\n"
      "  n=$1 src=$2 to=$3 stall=$4; shift 4\n"
      "  $H play --model model.glb --source $src --stats $n.stats.json --poses $n.poses.jsonl > $n.play.log 2>&1 & P=$!\n"
      "  i=0; until grep -q \"source $src\" $n.play.log; do i=$((i+1)); "
      "[ $i -gt 1200 ] && { cat $n.play.log; exit 7; }; sleep 0.05; done\n"
      "  $H -q sim --model model.glb --to $to --fd --duration 2 \"$@\" & S=$!\n"
      // the stall: half a second into the simulator's frames (its start takes a while in UML)
      "  if [ $stall = 1 ]; then candump -n 1 vcan0 > /dev/null; sleep 0.5; kill -STOP $P; sleep 0.5; kill -CONT $P; fi\n"
      "  wait $S || exit 8; sleep 0.3; kill -INT $P; wait $P || { cat $n.play.log; exit 9; }\n"
      "  grep 'play:' $n.play.log | tail -n 1\n"
      "}\n"
      // udp, can, udp, can: the host's load drifts, both see the same
      "play_run udp1 udp:127.0.0.1:20400 udp:127.0.0.1:20400 0\n"
      "play_run can1 can:vcan0 can:vcan0 0\n"
      "play_run udp2 udp:127.0.0.1:20401 udp:127.0.0.1:20401 0\n"
      "play_run can2 can:vcan0 can:vcan0 0\n"
      // 960 Hz: the stall's 2,400 frames are more than one read takes in (1,024).
      "candump -L -r 4000000 vcan0 > stall.candump.log & CD=$!\n"
      "play_run stall can:vcan0 can:vcan0 1 --rate 960\n"
      // candump writes a text line per frame through UML's trapped syscalls and can trail the bus
      // by more than the run's end: SIGINT only once its log has stopped growing (it drops what
      // its socket still holds when told to stop).
      "a=-1; b=$(wc -c < stall.candump.log); while [ $a != $b ]; do sleep 0.5; a=$b; b=$(wc -c < stall.candump.log); done\n"
      "kill -INT $CD; wait $CD\n"
      "$H -q can-decode stall.candump.log --no-print --stats stall.log.json || exit 10\n";
  const UmlRun r = RunInUml(script, dir_, 240);  // 36 s quiet, 88-109 s beside two builds
  HANDRIG_SKIP_UNLESS_UML_RAN(r);
  ASSERT_EQ(r.code, 0) << r.output;
  std::map<std::string, int> skinned;
  for (const char* run : {"udp1", "can1", "udp2", "can2", "stall"}) {
    const nlohmann::json j = ReadJson(Path(std::string(run) + ".stats.json"));
    skinned[run] = j["skinned"].get<int>();
    // 960 Hz is more than play keeps up with in UML (one CPU, every syscall trapped): it skips most.
    EXPECT_GT(skinned[run], 1) << run << ": " << j.dump(1);
    EXPECT_EQ(j["link"]["lost"], 0) << run << ": " << j.dump(1);
  }
  // Keeping up at 240 Hz: over 100 of the 480 samples skinned, in the less disturbed of each
  // transport's two runs (a loaded host stops the single-CPU guest for most of a second at times:
  // one CAN run skinned 40 of 480 beside a benchmark and a build, one solve taking 0.69 s).
  EXPECT_GT(std::max(skinned["udp1"], skinned["udp2"]), 100);
  EXPECT_GT(std::max(skinned["can1"], skinned["can2"]), 100);
  const nlohmann::json stall = ReadJson(Path("stall.stats.json"));
  // can-utils saw the same bus: every frame candump logged reached play, and every sample.
  const nlohmann::json log = ReadJson(Path("stall.log.json"));
  EXPECT_EQ(stall["link"]["frames"], log["frames"]) << log.dump(1);
  EXPECT_EQ(stall["samples_in"].get<int>() * 16, log["samples"].get<int>()) << log.dump(1);  // 16 sensors each
  EXPECT_EQ(log["lost"], 0);
  // Each run's median latency, and its median wait (latency without the solve and skin: the
  // transport's part). The host is shared: of each transport's two runs the less disturbed one
  // counts (best of two), the same rule for both.
  auto medians = [&](const char* run, double* wait) {
    std::vector<double> v, w;
    for (const auto& line : ReadLines(Path(std::string(run) + ".poses.jsonl"))) {
      v.push_back(line["latency_ms"]);
      w.push_back(line["latency_ms"].get<double>() - line["solve_skin_ms"].get<double>());
    }
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    std::sort(w.begin(), w.end());
    *wait = w[w.size() / 2];
    return v[v.size() / 2];
  };
  double wait_udp1 = 0, wait_udp2 = 0, wait_can1 = 0, wait_can2 = 0;
  const double udp1 = medians("udp1", &wait_udp1), udp2 = medians("udp2", &wait_udp2);
  const double can1 = medians("can1", &wait_can1), can2 = medians("can2", &wait_can2);
  const double udp_ms = std::min(udp1, udp2), can_ms = std::min(can1, can2);
  std::printf("play latency medians in UML (ms): udp %.3f %.3f, can %.3f %.3f; waits udp %.3f %.3f, can %.3f %.3f\n",
              udp1, udp2, can1, can2, wait_udp1, wait_udp2, wait_can1, wait_can2);
  // Stale: a backlog sample, older than half the stall when play took it (its latency without
  // the solve and skin; the sample being skinned when the stall hit is not a stale one).
  size_t stale = 0;
  for (const auto& line : ReadLines(Path("stall.poses.jsonl"))) {
    stale += line["latency_ms"].get<double>() - line["solve_skin_ms"].get<double>() > 250;
  }
  std::printf("play latency, best of two: udp %.3f ms, can %.3f ms, ratio %.2f; 0.5 s stall at 960 Hz: %zu stale "
              "samples, %s skipped, latency %s\n",
              udp_ms, can_ms, can_ms / udp_ms, stale, stall["skipped"].dump().c_str(), stall["latency_ms"].dump().c_str());
  // The ratio is the figure (printed above; 0.99-1.05 on a quiet machine, README). A shared
  // 2-core machine swings single runs by milliseconds (2.1 seen under a parallel suite), so the
  // test asserts what a backlog of old samples breaks - the 1,273 ms against ~1.4 ms over
  // UDP - rather than a timing: no more than 5 times UDP's latency in the same guest.
  EXPECT_LE(can_ms, 5.0 * udp_ms) << r.output;
  EXPECT_LE(stale, 1u) << stall.dump(1);
  EXPECT_GT(stall["skipped"].get<int>(), 0) << stall.dump(1);  // the backlog went by unskinned
}

// `serve --source can:vcan0`: the simulator's hand on vcan0 reaches a browser's live stream
// (curl in the guest) and /health counts the samples the socket delivered.
TEST_F(CanUml, ServeStreamsTheHandFromSocketCan) {
  fs::create_directories(dir_ / "models");
  WriteTestModel(Path("models/alice.glb"));
  const std::string script =
      GuestPrelude() +
      "$H serve models --listen 127.0.0.1:18080 --model alice --source can:vcan0 > serve.log 2>&1 & SV=$!\n"
      "i=0; until grep -q serving serve.log; do i=$((i+1)); [ $i -gt 1200 ] && { cat serve.log; exit 7; }; sleep 0.05; done\n"
      "curl -sN --max-time 5 http://127.0.0.1:18080/live > live.txt & C=$!\n"
      "sleep 0.5\n"
      "$H -q sim --model models/alice.glb --to can:vcan0 --duration 1.5 || exit 8\n"
      "sleep 0.3; curl -s http://127.0.0.1:18080/health > health.json || exit 9\n"
      "wait $C; kill -INT $SV; wait $SV\n";
  const UmlRun r = RunInUml(script, dir_, 90);
  HANDRIG_SKIP_UNLESS_UML_RAN(r);
  ASSERT_EQ(r.code, 0) << r.output << Read(Path("serve.log"));
  const nlohmann::json health = ReadJson(Path("health.json"));
  const auto& live = health["live"];
  EXPECT_EQ(live["source"], "can:vcan0") << health.dump(1);
  EXPECT_GT(live["samples"].get<int>(), 100) << health.dump(1);  // of 360 sent; newest wins
  EXPECT_GT(live["poses_published"].get<int>(), 100) << health.dump(1);
  const std::string stream = Read(Path("live.txt"));
  std::printf("serve over can:vcan0 in UML: %s samples taken, %s poses published, %zu stream events\n",
              live["samples"].dump().c_str(), live["poses_published"].dump().c_str(), Count(stream, "\ndata: "));
  EXPECT_GT(Count(stream, "\ndata: "), 100u) << stream.substr(0, 400);
}

}  // namespace
}  // namespace handrig::test
