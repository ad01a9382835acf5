// The frame-to-sample assembler, one fault at a time.
#include <gtest/gtest.h>

#include <algorithm>
#include <utility>

#include "io/can/sample_assembler.h"

namespace handrig::io {
namespace {

constexpr int64_t kPeriodNs = 1'000'000'000 / 240;

SensorReading Reading(int sensor, int counter) {
  SensorReading r;
  r.sensor = static_cast<uint8_t>(sensor);
  r.position_mm = {float(sensor * 10 + counter * 0.05), float(-counter * 0.1), 300.0f};
  r.orientation = {0, 0, 0, 1};
  return r;
}

// Frames of `periods` SYNC periods for `sensors` sensors starting at counter `first`:
// SYNC, then per sensor POSITION + ORIENTATION (classic) or one GROUP per 5 sensors (FD).
std::vector<CanFrame> Stream(int sensors, int periods, bool fd, int first = 0) {
  std::vector<CanFrame> frames;
  for (int p = 0; p < periods; ++p) {
    const uint16_t c = static_cast<uint16_t>(first + p);
    const int64_t t = 1'700'000'000'000'000'000 + p * kPeriodNs;
    auto add = [&](CanFrame f, int64_t offset) {
      f.timestamp_ns = t + offset;
      frames.push_back(f);
    };
    add(EncodeSync(c), 0);
    if (fd) {
      for (int s0 = 0, node = 0; s0 < sensors; s0 += 5, ++node) {
        std::vector<SensorReading> rs;
        for (int s = s0; s < std::min(sensors, s0 + 5); ++s) rs.push_back(Reading(s, c));
        add(EncodeGroupFrame(static_cast<uint8_t>(node), c, rs), 100000 + node * 1000);
      }
    } else {
      for (int s = 0; s < sensors; ++s) add(EncodePositionFrame(c, Reading(s, c)), 100000 + s * 1000);
      for (int s = 0; s < sensors; ++s) add(EncodeOrientationFrame(c, Reading(s, c)), 500000 + s * 1000);
    }
  }
  return frames;
}

struct Result {
  LinkStats stats;
  std::vector<SensorSample> samples;
};

Result Assemble(const std::vector<CanFrame>& frames, AssemblerOptions options = {}) {
  SampleAssembler a(options);
  Result r;
  for (const auto& f : frames) a.Push(f, r.samples);
  a.Flush();
  r.stats = a.stats();
  return r;
}

size_t Find(const std::vector<CanFrame>& frames, uint32_t id, uint16_t counter) {
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].id == id && (frames[i].data[0] | frames[i].data[1] << 8) == counter) return i;
  }
  ADD_FAILURE() << "no frame " << id << "/" << counter;
  return 0;
}

// Every error count is zero but the one or two named.
void ExpectClean(const LinkStats& s, const std::string& except = "", const std::string& also = "") {
  const std::pair<const char*, uint64_t> counts[] = {{"lost", s.lost}, {"duplicated", s.duplicated},
                                                     {"reordered", s.reordered}, {"late", s.late},
                                                     {"malformed", s.malformed}, {"unknown", s.unknown_ids}};
  for (const auto& [name, count] : counts) {
    if (except != name && also != name) {
      EXPECT_EQ(count, 0u) << name;
    }
  }
  EXPECT_EQ(s.resyncs, 0u);
}

TEST(CanAssembler, CleanClassicStream) {
  const auto frames = Stream(3, 50, false);
  const Result r = Assemble(frames);
  ExpectClean(r.stats);
  EXPECT_EQ(r.stats.frames, frames.size());
  EXPECT_EQ(r.stats.sync_frames, 50u);
  EXPECT_EQ(r.stats.data_frames, 300u);
  ASSERT_EQ(r.samples.size(), 150u);
  for (int s = 0; s < 3; ++s) EXPECT_EQ(r.stats.sensors[s].samples, 50u);
  const SensorSample& x = r.samples.back();
  EXPECT_EQ(x.sensor, 2);
  EXPECT_EQ(x.counter, 49);
  EXPECT_NEAR(x.position_mm[0], 20 + 49 * 0.05, 0.026);
  EXPECT_NEAR(x.position_mm[1], -4.9, 0.026);
  EXPECT_EQ(x.sync_ns, 1'700'000'000'000'000'000 + 49 * kPeriodNs);
  EXPECT_EQ(x.first_frame_ns, x.sync_ns + 102000);
  EXPECT_EQ(x.arrival_ns, x.sync_ns + 502000);
  EXPECT_FALSE(x.out_of_order);
}

TEST(CanAssembler, CleanFdStream) {
  const Result r = Assemble(Stream(16, 40, true));
  ExpectClean(r.stats);
  EXPECT_EQ(r.samples.size(), 16u * 40u);
  EXPECT_EQ(r.stats.data_frames, 4u * 40u);
  EXPECT_EQ(r.stats.sensors[15].samples, 40u);
}

TEST(CanAssembler, LostFrame) {
  auto frames = Stream(3, 50, false);
  frames.erase(frames.begin() + Find(frames, kPositionIdBase + 1, 20));
  const Result r = Assemble(frames);
  ExpectClean(r.stats, "lost");
  EXPECT_EQ(r.stats.lost, 1u);
  EXPECT_EQ(r.stats.sensors[1].samples, 49u);
  EXPECT_EQ(r.stats.sensors[1].missing, 1u);
  EXPECT_EQ(r.stats.sensors[0].missing, 0u);
}

TEST(CanAssembler, LostGroupFrameLosesItsSensors) {
  auto frames = Stream(7, 30, true);
  frames.erase(frames.begin() + Find(frames, kGroupIdBase + 0, 10));
  const Result r = Assemble(frames);
  EXPECT_EQ(r.stats.lost, 1u);
  for (int s = 0; s < 5; ++s) EXPECT_EQ(r.stats.sensors[s].missing, 1u);
  EXPECT_EQ(r.stats.sensors[5].missing, 0u);
}

TEST(CanAssembler, DuplicatedFrame) {
  auto frames = Stream(3, 50, false);
  const size_t i = Find(frames, kOrientationIdBase + 2, 30);
  frames.insert(frames.begin() + i + 1, frames[i]);
  const Result r = Assemble(frames);
  ExpectClean(r.stats, "duplicated");
  EXPECT_EQ(r.stats.duplicated, 1u);
  EXPECT_EQ(r.stats.sensors[2].samples, 50u);
  EXPECT_EQ(r.samples.size(), 150u);
}

TEST(CanAssembler, ReorderedFrame) {
  auto frames = Stream(3, 50, false);
  // ORIENTATION of sensor 0, counter 10, arrives right after counter 11's.
  const size_t i = Find(frames, kOrientationIdBase + 0, 10);
  const CanFrame held = frames[i];
  frames.erase(frames.begin() + i);
  frames.insert(frames.begin() + Find(frames, kOrientationIdBase + 0, 11) + 1, held);
  const Result r = Assemble(frames);
  ExpectClean(r.stats, "reordered");
  EXPECT_EQ(r.stats.reordered, 1u);
  EXPECT_EQ(r.stats.sensors[0].samples, 50u);
  EXPECT_EQ(r.stats.sensors[0].missing, 0u);
  EXPECT_EQ(r.stats.sensors[0].out_of_order, 1u);
  const auto late = std::find_if(r.samples.begin(), r.samples.end(),
                                 [](const SensorSample& s) { return s.sensor == 0 && s.counter == 10; });
  ASSERT_NE(late, r.samples.end());
  EXPECT_TRUE(late->out_of_order);
}

TEST(CanAssembler, LateFrame) {
  auto frames = Stream(3, 200, false);
  const size_t i = Find(frames, kPositionIdBase + 1, 10);
  const CanFrame held = frames[i];
  frames.erase(frames.begin() + i);
  frames.insert(frames.begin() + Find(frames, kPositionIdBase + 1, 10 + SequenceWindow::kWindow + 5), held);
  const Result r = Assemble(frames);
  ExpectClean(r.stats, "late", "lost");
  EXPECT_EQ(r.stats.late, 1u);
  EXPECT_EQ(r.stats.lost, 1u);  // given up before it came
  EXPECT_EQ(r.stats.sensors[1].missing, 1u);
  EXPECT_EQ(r.stats.sensors[1].samples, 199u);
}

TEST(CanAssembler, UnknownIdentifiers) {
  auto frames = Stream(2, 10, false);
  CanFrame odd;
  odd.id = 0x7FF;
  odd.len = 1;
  frames.insert(frames.begin() + 5, odd);
  odd.flags = kCanExtended;
  odd.id = 0x100;  // a protocol number, but 29-bit
  frames.insert(frames.begin() + 9, odd);
  const Result r = Assemble(frames);
  ExpectClean(r.stats, "unknown");
  EXPECT_EQ(r.stats.unknown_ids, 2u);
  EXPECT_EQ(r.stats.unknown_id_counts.at("0x7FF"), 1u);
  EXPECT_EQ(r.stats.unknown_id_counts.at("0x00000100"), 1u);
  EXPECT_EQ(r.samples.size(), 20u);
}

TEST(CanAssembler, WrongLengthIsMalformedAndLeavesAGap) {
  auto frames = Stream(2, 20, false);
  frames[Find(frames, kPositionIdBase + 0, 5)].len = 6;
  const Result r = Assemble(frames);
  EXPECT_EQ(r.stats.malformed, 1u);
  EXPECT_EQ(r.stats.malformed_by_problem.at("wrong length"), 1u);
  EXPECT_EQ(r.stats.lost, 1u);
  EXPECT_EQ(r.stats.sensors[0].missing, 1u);
}

TEST(CanAssembler, ValueOutOfRangeIsMalformed) {
  auto frames = Stream(2, 20, true);
  CanFrame& g = frames[Find(frames, kGroupIdBase, 7)];
  g.data[3 + 12 + 1] = 0x00;  // second slot's x = -32768 (bits 7-22 of the slot)
  g.data[3 + 12 + 2] = 0x40;
  g.data[3 + 12 + 0] &= 0x7F;
  const Result r = Assemble(frames);
  EXPECT_EQ(r.stats.malformed, 1u);
  EXPECT_EQ(r.stats.malformed_by_problem.at("value out of range"), 1u);
}

TEST(CanAssembler, ClampedPositionIsDeliveredAndCounted) {
  std::vector<CanFrame> frames;
  SensorReading r = Reading(4, 0);
  r.position_mm[2] = 2500;
  frames.push_back(EncodePositionFrame(0, r));
  frames.push_back(EncodeOrientationFrame(0, r));
  const Result out = Assemble(frames);
  ASSERT_EQ(out.samples.size(), 1u);
  EXPECT_TRUE(out.samples[0].clamped);
  EXPECT_EQ(out.stats.sensors[4].clamped, 1u);
}

TEST(CanAssembler, SensorGoesSilentAndComesBack) {
  auto frames = Stream(3, 480, false);
  // Sensor 2 silent from counter 100 to 219 (0.5 s at 240 Hz).
  std::erase_if(frames, [](const CanFrame& f) {
    const int c = f.data[0] | f.data[1] << 8;
    const bool sensor2 = f.id == kPositionIdBase + 2 || f.id == kOrientationIdBase + 2;
    return sensor2 && c >= 100 && c < 220;
  });
  const Result r = Assemble(frames);
  EXPECT_EQ(r.stats.lost, 240u);
  EXPECT_EQ(r.stats.sensors[2].missing, 120u);
  EXPECT_EQ(r.stats.sensors[2].samples, 360u);
  EXPECT_EQ(r.stats.sensors[2].silences, 1u);
  EXPECT_NEAR(r.stats.sensors[2].longest_silence_ns * 1e-9, 121.0 / 240, 1e-3);
  EXPECT_EQ(r.stats.sensors[1].silences, 0u);
}

TEST(CanAssembler, ErrorFramesAndBusOff) {
  auto frames = Stream(1, 5, false);
  CanFrame e;
  e.flags = kCanError;
  e.id = 0x40;  // CAN_ERR_BUSOFF
  e.len = 8;
  frames.insert(frames.begin() + 2, e);
  e.id = 0x04;  // controller problem
  frames.insert(frames.begin() + 4, e);
  const Result r = Assemble(frames);
  ExpectClean(r.stats);
  EXPECT_EQ(r.stats.error_frames, 2u);
  EXPECT_EQ(r.stats.bus_off, 1u);
  EXPECT_EQ(r.samples.size(), 5u);
}

TEST(CanAssembler, CounterWrapsWithoutLoss) {
  const Result r = Assemble(Stream(2, 40, false, 65520));
  ExpectClean(r.stats);
  EXPECT_EQ(r.samples.size(), 80u);
  EXPECT_EQ(r.samples.back().counter, static_cast<uint16_t>(65520 + 39));
  EXPECT_EQ(r.samples.back().sequence - r.samples.front().sequence, 39u);
}

TEST(CanAssembler, CounterRestartResyncs) {
  auto frames = Stream(2, 300, false);
  const auto again = Stream(2, 20, false);  // the SYNC master restarted at 0
  frames.insert(frames.end(), again.begin(), again.end());
  const Result r = Assemble(frames);
  EXPECT_EQ(r.stats.resyncs, 5u);  // SYNC + 2 x POSITION + 2 x ORIENTATION
  EXPECT_EQ(r.stats.late, 5u * (SequenceWindow::kResyncAfter - 1));
  EXPECT_EQ(r.stats.lost, 0u);
  // After the restart, samples flow again.
  EXPECT_EQ(r.samples.back().counter, 19);
}

}  // namespace
}  // namespace handrig::io
