// The simulator end to end in one process: motion -> frames -> (log file | UDP loopback) ->
// assembler; decoded samples equal the truth to within the protocol's resolution and the link
// statistics equal what the simulator injected, exactly.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "io/can/bus_capacity.h"
#include "io/can/sample_assembler.h"
#include "io/can/transport.h"
#include "tools/sim/hand_motion.h"
#include "tools/sim/simulator.h"

namespace handrig::sim {
namespace {

// Rotation angle between a decoded (float) and a true quaternion, from the relative rotation's
// vector part: acos of a dot product would drown 0.01 deg in float rounding.
double AngleDeg(const std::array<float, 4>& a, const glm::dquat& b) {
  const glm::dquat r = glm::conjugate(b) * glm::normalize(glm::dquat(a[3], a[0], a[1], a[2]));
  return 2.0 * std::atan2(glm::length(glm::dvec3(r.x, r.y, r.z)), std::fabs(r.w)) * 180.0 / 3.14159265358979323846;
}

struct Truth {
  std::map<std::pair<uint64_t, int>, RigidTransform> poses;  // (period, sensor) -> pose
};

SimulatorOptions Faulty(bool fd, uint64_t seed) {
  SimulatorOptions o;
  o.fd = fd;
  o.duration_s = 2.0;
  o.rate_hz = 240;
  o.start_ns = 1'700'000'000'000'000'000;
  o.faults.loss = 0.02;
  o.faults.duplicate = 0.02;
  o.faults.reorder = 0.02;
  o.faults.corrupt = 0.02;
  o.faults.jitter_ms = 1.0;
  o.faults.seed = seed;
  o.faults.dropouts = {{3, 0.5, 0.9}, {12, 1.2, 1.3}};
  return o;
}

// Silences are gaps in arrival time: only a stream with the simulated timing (a log) has them.
void ExpectStatsMatch(const io::LinkStats& got, const InjectedFaults& want, const SensorLayout& layout,
                      bool timed = true) {
  EXPECT_EQ(got.frames, want.frames);
  EXPECT_EQ(got.sync_frames, want.sync_frames);
  EXPECT_EQ(got.data_frames, want.data_frames);
  EXPECT_EQ(got.lost, want.lost());
  EXPECT_EQ(got.duplicated, want.duplicated);
  EXPECT_EQ(got.reordered, want.reordered);
  EXPECT_EQ(got.late, 0u);
  EXPECT_EQ(got.malformed, want.corrupted);
  EXPECT_EQ(got.malformed_by_problem, want.corrupted_by_problem);
  EXPECT_EQ(got.unknown_ids, 0u);
  for (const auto& m : layout.sensors) {
    EXPECT_EQ(got.sensors[m.id].samples, want.samples[m.id]) << "sensor " << m.id;
    EXPECT_EQ(got.sensors[m.id].missing, want.missing[m.id]) << "sensor " << m.id;
    if (timed) {
      EXPECT_EQ(got.sensors[m.id].silences, want.silences[m.id]) << "sensor " << m.id;
    }
  }
  // The faults really happened.
  EXPECT_GT(want.dropped, 0u);
  EXPECT_GT(want.duplicated, 0u);
  EXPECT_GT(want.reordered, 0u);
  EXPECT_GT(want.corrupted, 0u);
  EXPECT_EQ(want.silences[3], 1u);
  EXPECT_EQ(want.silences[12], 1u);  // 0.1 s dropout: 24 silent periods, a 104 ms gap
}

void ExpectSamplesMatchTruth(const std::vector<io::SensorSample>& samples, const Truth& truth, bool fd) {
  double worst_mm = 0, worst_deg = 0;
  for (const auto& s : samples) {
    const auto it = truth.poses.find({s.sequence - samples.front().sequence + 0, s.sensor});
    ASSERT_NE(it, truth.poses.end());
    for (int a = 0; a < 3; ++a) worst_mm = std::max(worst_mm, std::fabs(s.position_mm[a] - it->second.translation[a]));
    worst_deg = std::max(worst_deg, AngleDeg(s.orientation, it->second.rotation));
  }
  EXPECT_LE(worst_mm, io::kPositionStepMm / 2 + 1e-3);
  EXPECT_LT(worst_deg, 0.05);
  EXPECT_LT(worst_deg, fd ? 0.035 : 0.01);
}

TEST(CanSim, MotionsStayWithinLimitsAndAreSmooth) {
  for (const auto& name : MotionNames()) {
    HandMotionState prev = EvaluateMotion(name, 0.0);
    double largest_step = 0;
    for (int i = 1; i <= 4000; ++i) {
      const HandMotionState s = EvaluateMotion(name, i * 0.002);
      EXPECT_TRUE(WithinLimits(s.angles)) << name;
      for (int j = 0; j < kJointCount; ++j) {
        largest_step = std::max(largest_step, std::fabs(s.angles[j].flexion_deg - prev.angles[j].flexion_deg));
      }
      largest_step = std::max(largest_step, glm::length(s.root.translation - prev.root.translation));
      const double turn = 2 * std::acos(std::min(1.0, std::fabs(glm::dot(s.root.rotation, prev.root.rotation))));
      largest_step = std::max(largest_step, turn * 180 / 3.14159265358979323846);
      prev = s;
    }
    EXPECT_LT(largest_step, 1.0) << name << " jumps (deg or mm per 2 ms)";
    EXPECT_GT(largest_step, 0.01) << name << " does not move";
  }
  EXPECT_THROW(EvaluateMotion("juggle", 0), std::invalid_argument);
}

TEST(CanSim, DropoutSpecsParse) {
  const Dropout d = ParseDropout("3:0.5-1.25");
  EXPECT_EQ(d.sensor, 3);
  EXPECT_DOUBLE_EQ(d.t0_s, 0.5);
  EXPECT_DOUBLE_EQ(d.t1_s, 1.25);
  for (const char* bad : {"3", "3:1", "x:0-1", "3:2-1", "40:0-1", "3:0-1x", "-1:0-1"}) {
    EXPECT_THROW(ParseDropout(bad), std::invalid_argument) << bad;
  }
}

TEST(CanSim, PeriodsCarryJointsAndSensorPosesAtTheirTime) {
  SimulatorOptions o;
  o.motion = "grasp";
  o.rate_hz = 100;
  o.duration_s = 1;
  SensorNetworkSimulator sim(o);
  SimPeriod p;
  for (int i = 0; i < 37; ++i) ASSERT_TRUE(sim.Next(p));
  EXPECT_DOUBLE_EQ(p.t_s, 0.36);
  const HandMotionState want = EvaluateMotion("grasp", 0.36);
  EXPECT_DOUBLE_EQ(p.state.angles[JointIndex(Joint::IndexPhalanxProximal)].flexion_deg,
                   want.angles[JointIndex(Joint::IndexPhalanxProximal)].flexion_deg);
  // Sensor 6 rides the index distal phalanx: its pose is that joint's transform times its offset.
  const auto& mount = sim.options().layout.sensors[6];
  const RigidTransform expected = Compose(p.joints[mount.joint], mount.offset);
  EXPECT_NEAR(glm::length(p.sensors[6].pose.translation - expected.translation), 0, 1e-9);
  EXPECT_EQ(p.frames.front().id, io::kSyncId);
  EXPECT_EQ(p.frames.size(), 1u + 2u * 16u);
}

TEST(CanSim, SameSeedSameFrames) {
  auto frames = [](uint64_t seed) {
    SensorNetworkSimulator sim(Faulty(false, seed));
    std::vector<io::CanFrame> all;
    SimPeriod p;
    while (sim.Next(p)) all.insert(all.end(), p.frames.begin(), p.frames.end());
    return all;
  };
  const auto a = frames(4), b = frames(4), c = frames(5);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].data, b[i].data);
    EXPECT_EQ(a[i].timestamp_ns, b[i].timestamp_ns);
  }
  EXPECT_NE(a.size(), c.size());
}

// Frames follow each other at the configured bit rates, worst-case lengths (bus_capacity.h).
TEST(CanSim, FramesAreSpacedByTheirBitsAtTheBitRate) {
  for (const double bps : {1e6, 500e3, 125e3}) {
    SimulatorOptions o;
    o.nominal_bps = bps;
    o.rate_hz = 20;  // room for a whole period even at 125 kbit/s
    o.duration_s = 0.1;
    SensorNetworkSimulator sim(o);
    SimPeriod p;
    ASSERT_TRUE(sim.Next(p));
    ASSERT_EQ(p.frames.size(), 33u);
    EXPECT_EQ(p.frames[1].timestamp_ns - p.frames[0].timestamp_ns, std::llround(io::ClassicFrameBits(2, false) * 1e9 / bps));
    EXPECT_EQ(p.frames[2].timestamp_ns - p.frames[1].timestamp_ns, std::llround(io::ClassicFrameBits(8, false) * 1e9 / bps));
    // The period's bus time is what can-capacity counts.
    const int64_t last = p.frames.back().timestamp_ns + std::llround(io::ClassicFrameBits(8, false) * 1e9 / bps);
    EXPECT_NEAR((last - p.frames[0].timestamp_ns) * 1e-9, io::SamplePeriodBusSeconds(o.Bus(), 16), 33e-9);
    EXPECT_DOUBLE_EQ(o.BusLoad(), io::BusLoad(o.Bus(), 16, 20));
  }
  SimulatorOptions fd;
  fd.fd = true;
  fd.data_bps = 2e6;
  fd.duration_s = 0.1;
  SensorNetworkSimulator sim(fd);
  SimPeriod p;
  ASSERT_TRUE(sim.Next(p));
  const auto bits = io::CanFdFrameBits(64, false);
  EXPECT_EQ(p.frames[2].timestamp_ns - p.frames[1].timestamp_ns, std::llround(bits.nominal * 1e3 + bits.data * 500.0));
  EXPECT_EQ(fd.Bus().name, "CAN FD 1/2 Mbit/s");
}

TEST(CanSim, LoadSaysWhatFitsAndBitRatesAreChecked) {
  SimulatorOptions o;  // 16 sensors, 240 Hz, classic 1 Mbit/s: the bus cannot carry it
  o.layout = DefaultSensorLayout(o.skeleton);
  EXPECT_GT(o.BusLoad(), 1.0);
  o.fd = true;  // CAN FD 1/5 Mbit/s: 16 % of it
  EXPECT_LT(o.BusLoad(), 0.2);
  EXPECT_TRUE(o.Validate()) << o.Validate().why;
  o.nominal_bps = 2e6;
  EXPECT_EQ(o.Validate().why, "--bitrate must be 10000..1000000 bit/s");
  EXPECT_THROW(SensorNetworkSimulator{o}, std::invalid_argument);  // the simulator refuses them too
  o.nominal_bps = 1e6;
  o.data_bps = 500e3;
  EXPECT_EQ(o.Validate().why, "--data-bitrate must be --bitrate..12000000 bit/s");
  o.data_bps = 5e6;
  o.faults.dropouts.push_back({99, 0.0, 1.0});
  EXPECT_EQ(o.Validate().why, "--dropout: sensor 99 is not in layout '" + o.layout.name + "'");
}

class LogRoundTrip : public ::testing::TestWithParam<bool> {};

TEST_P(LogRoundTrip, SamplesAndStatsSurviveALogFile) {
  const bool fd = GetParam();
  const auto dir = std::filesystem::temp_directory_path() / ("handrig-sim-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "session.log").string();
  SensorNetworkSimulator sim(Faulty(fd, 21));
  Truth truth;
  {
    auto sink = io::OpenCanSink(path);
    SimPeriod p;
    while (sim.Next(p)) {
      for (const auto& s : p.sensors) truth.poses[{p.index, s.id}] = s.pose;
      sink->Send(p.frames);
    }
    sink->Close();
  }
  auto source = io::OpenCanSource(path);
  io::SampleAssembler assembler;
  std::vector<io::CanFrame> frames;
  std::vector<io::SensorSample> samples;
  while (source->Receive(frames, 0)) {
  }
  for (const auto& f : frames) assembler.Push(f, samples);
  assembler.Flush();
  EXPECT_EQ(source->stats().bad_lines, 0u);
  ExpectStatsMatch(assembler.stats(), sim.injected(), sim.options().layout);
  ASSERT_FALSE(samples.empty());
  ASSERT_EQ(samples.front().counter, 0);  // the first period is never faulted
  ExpectSamplesMatchTruth(samples, truth, fd);
  // Arrival times are the log's timestamps; every sample with a SYNC seen carries its time.
  size_t with_sync = 0;
  for (const auto& s : samples) {
    EXPECT_GE(s.arrival_ns, s.first_frame_ns);
    with_sync += s.sync_ns != 0;
  }
  EXPECT_GT(with_sync, samples.size() * 9 / 10);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(ClassicAndFd, LogRoundTrip, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Fd" : "Classic"; });

class UdpRoundTrip : public ::testing::TestWithParam<bool> {};

TEST_P(UdpRoundTrip, SamplesAndStatsSurviveUdpLoopback) {
  const bool fd = GetParam();
  auto source = io::OpenUdpSource("127.0.0.1", 0);
  auto sink = io::OpenUdpSink("127.0.0.1", source->local_port());
  SensorNetworkSimulator sim(Faulty(fd, 33));
  Truth truth;
  io::SampleAssembler assembler;
  std::vector<io::CanFrame> frames;
  std::vector<io::SensorSample> samples;
  SimPeriod p;
  while (sim.Next(p)) {
    for (const auto& s : p.sensors) truth.poses[{p.index, s.id}] = s.pose;
    sink->Send(p.frames);
    // Take this period's datagrams before sending the next: nothing overflows the socket.
    for (int i = 0; i < 200 && source->stats().frames < sink->stats().frames; ++i) {
      frames.clear();
      source->Receive(frames, 10);
      for (const auto& f : frames) assembler.Push(f, samples);
    }
    ASSERT_EQ(source->stats().frames, sink->stats().frames) << "loopback lost datagrams";
  }
  assembler.Flush();
  EXPECT_EQ(source->stats().bad_datagrams, 0u);
  EXPECT_EQ(source->stats().datagram_sequence_gaps, 0u);
  ExpectStatsMatch(assembler.stats(), sim.injected(), sim.options().layout, /*timed=*/false);
  ExpectSamplesMatchTruth(samples, truth, fd);
}

INSTANTIATE_TEST_SUITE_P(ClassicAndFd, UdpRoundTrip, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Fd" : "Classic"; });

}  // namespace
}  // namespace handrig::sim
