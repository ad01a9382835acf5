#include "tools/app/play_session.h"

#include <spdlog/spdlog.h>

namespace handrig::app {

PlaySession::PlaySession(const io::HandModel& model, const PlaySessionOptions& options)
    : model_(model), skeleton_(SkeletonFromModel(model)), layout_(LoadSensorLayout(options.layout, skeleton_)),
      solver_(skeleton_, layout_), source_(options.source, layout_), calibrate_(options.calibrate),
      log_name_(options.log_name) {}

PlaySession::Step PlaySession::Next(int wait_ms, SessionPose* out) {
  if (!source_.Poll(wait_ms)) return Step::Ended;
  if (!source_.ready()) return Step::Idle;
  HandSample sample = source_.Take();
  taken_.fetch_add(1);
  if (calibrate_ && !calibrated_) {
    if (sample.readings < layout_.sensors.size()) return Step::Idle;  // the reference needs every sensor
    solver_.Calibrate(sample.sensors);
    calibrated_ = true;
    spdlog::info("{}: calibrated the sensor mounts on sample {} (the reference pose)", log_name_, sample.counter);
  }
  out->solve_start = std::chrono::steady_clock::now();
  out->pose = solver_.Solve(sample.sensors);
  out->sample = sample;
  solved_.fetch_add(1);
  return Step::Solved;
}

}  // namespace handrig::app
