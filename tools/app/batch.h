// `handrig batch`: every scan of a folder or manifest through the rig pipeline
// (rig_pipeline.h), pipelined, resumable and sharded; and the merge of the shards' summaries.
#pragma once

#include <string>

#include "tools/app/device.h"
#include "tools/app/landmark_options.h"

namespace handrig::app {

struct BatchRequest {
  std::string input;               // folder or manifest
  std::string out;                 // -o OUT_DIR
  unsigned jobs = 0;               // --jobs: encoding/writing threads (0: one per core)
  std::string shard = "0/1";       // --shard I/N
  bool merge = false;              // --merge: combine OUT_DIR's shard summaries
  bool sequential = false;         // --sequential: one stage after another (the benchmark's baseline)
  bool force = false;              // --force: redo scans that are up to date
  bool figures = true;             // --no-figures turns them off
  std::string skeleton = "nested"; // --skeleton
  size_t target_vertices = 0;      // --target-vertices
  LandmarkOptionNames landmarks;   // --mode, --frame, --units, --hand (as rig)
  std::string weights = "auto";    // --weights
  std::string compression = "draco";  // --compression draco|none
  std::string keypoints = "webxr";    // --keypoints webxr|openxr|21
};

// The batch (or, with `merge`, the merge); returns the exit status: 0 when every scan is done
// or skipped, 1 when one failed, 130 when Ctrl-C/SIGTERM left some undone. quiet: no progress lines on stderr (the JSON lines on stdout
// stay). Throws BatchError for bad arguments or inputs.
int Batch(const BatchRequest& request, const DeviceChoice& device, bool quiet);

}  // namespace handrig::app
