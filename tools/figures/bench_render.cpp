// Frame cost of engine::OffscreenRenderer on a synthetic hand, against baselines measured in the
// same run: a renderer built per frame (what reuse saves), a full SetMesh per frame, the
// animation path (UpdateVertices + Render), Render alone (with and without MSAA), and the CPU
// rasteriser.
// Usage: bench_render [VERTICES] [SIZE_PX] [FRAMES]  (default 300000 720 6). Prints a Markdown table.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include "engine/offscreen_renderer.h"
#include "tools/figures/cpu_rasteriser.h"
#include "tools/synth/generate.h"
#include "core/vertex_normals.h"

using namespace handrig;

namespace {

double MedianMs(int reps, const std::function<void(int)>& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto a = std::chrono::steady_clock::now();
    f(r);
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const size_t vertices = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 300'000;
    const uint32_t size = argc > 2 ? static_cast<uint32_t>(std::strtoul(argv[2], nullptr, 10)) : 720;
    const int frames = argc > 3 ? std::max(1, std::atoi(argv[3])) : 6;
    synth::HandParams params;
    params.target_vertices = vertices;
    const io::Mesh mesh = synth::GenerateHand(params).mesh;
    std::vector<float> normals(mesh.positions.size()), moved = mesh.positions;
    ComputeVertexNormals(mesh.positions, mesh.indices, normals);
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (size_t i = 0; i < mesh.vertex_count(); ++i) {
      const glm::vec3 p(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]);
      lo = glm::min(lo, p), hi = glm::max(hi, p);
    }
    engine::RenderMesh rm;
    rm.positions = mesh.positions;
    rm.normals = normals;
    rm.indices = mesh.indices;
    engine::RenderFrame frame;
    frame.camera = engine::FrameBox(lo, hi, {0, -1, 0}, {0, 0, 1}, size, size, engine::Projection::Orthographic);
    std::vector<uint8_t> rgba(static_cast<size_t>(size) * size * 4);
    frame.rgba = rgba;
    std::vector<engine::Marker> markers(25);
    for (size_t k = 0; k < markers.size(); ++k) markers[k].position = glm::mix(lo, hi, static_cast<float>(k) / 24.0f);
    frame.markers = markers;
    // A frame of "animation": every vertex moves.
    auto animate = [&](int r) {
      const float dx = 0.2f * static_cast<float>(r % 7);
      for (size_t i = 0; i < moved.size(); i += 3) moved[i] = mesh.positions[i] + dx;
    };

    engine::Context ctx;
    engine::OffscreenRendererDesc desc;
    desc.width = desc.height = size;
    engine::OffscreenRenderer renderer(ctx, desc);
    renderer.SetMesh(rm);
    renderer.Render(frame);  // warm-up: pipelines, first-touch memory

    struct Row {
      std::string name;
      double ms;
    };
    std::vector<Row> rows;
    rows.push_back({"new renderer + SetMesh + Render per frame (baseline)", MedianMs(std::max(3, frames / 3), [&](int) {
                      engine::OffscreenRenderer fresh(ctx, desc);
                      fresh.SetMesh(rm);
                      fresh.Render(frame);
                    })});
    rows.push_back({"SetMesh + Render per frame", MedianMs(frames, [&](int) {
                      renderer.SetMesh(rm);
                      renderer.Render(frame);
                    })});
    rows.push_back({"UpdateVertices + Render per frame (animation)", MedianMs(frames, [&](int r) {
                      animate(r);
                      renderer.UpdateVertices(moved, normals);
                      renderer.Render(frame);
                    })});
    double device_ms = 0;
    rows.push_back({"Render only (static mesh)", MedianMs(frames, [&](int) {
                      renderer.Render(frame);
                      device_ms = renderer.last_device_ms();
                    })});
    engine::OffscreenRendererDesc single = desc;
    single.max_samples = 1;
    engine::OffscreenRenderer no_msaa(ctx, single);
    no_msaa.SetMesh(rm);
    no_msaa.Render(frame);
    rows.push_back({"Render only, MSAA off", MedianMs(frames, [&](int) { no_msaa.Render(frame); })});
    rows.push_back({"CPU rasteriser per frame", MedianMs(std::max(3, frames / 3), [&](int) {
                      figures::RasteriseCpu(rm, frame, size, size);
                    })});

    std::printf("offscreen renderer, %zu vertices / %zu triangles, %u x %u px, %u x MSAA, device %s\n\n",
                mesh.vertex_count(), mesh.triangle_count(), size, size, renderer.samples(), ctx.info().name.c_str());
    std::printf("| frame | median ms | vs baseline |\n|---|---:|---:|\n");
    for (const Row& r : rows) std::printf("| %s | %.2f | %.2fx |\n", r.name.c_str(), r.ms, rows[0].ms / r.ms);
    if (std::isfinite(device_ms)) std::printf("\nRender only, device time of the last frame: %.2f ms\n", device_ms);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
  }
  return 0;
}
