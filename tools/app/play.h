// `handrig play`: the personal model animated from a live session (play_session.h), skinned
// per solved sample on the GPU (newest sample wins), with latency statistics, PNG frames, the
// solved poses and the take.
#pragma once

#include <string>

#include "tools/app/device.h"

namespace handrig::app {

struct PlayRequest {
  std::string model, source, layout = "default", skinning = "lbs", record, render, stats, poses;
  std::string compression = "draco";  // of the take (--record): draco | none
  int render_size = 512;
  int render_every = 1;
  bool calibrate = false;  // the first complete sample is the reference (scan) pose
  double duration = 0;  // live sources: stop after this many seconds (0: until interrupted)
};

// Runs until the source ends, `duration` passes or SIGINT/SIGTERM comes, then writes the take
// and the statistics. Throws saying why for a bad request, model, layout or source, a device
// that cannot open, and a source that sent no sample.
void Play(const PlayRequest& request, const DeviceChoice& device);

}  // namespace handrig::app
