// What encoding a rigged model's mesh in spatial parts would give (issue 17: Draco alone is the
// time and the memory of `rig -o`; Draco's encoder is single-threaded and holds ~500 bytes per
// vertex while it runs). Reads a handrig .glb, then encodes its mesh (POSITION, NORMAL, JOINTS_0,
// WEIGHTS_0, the writer's quantisation and level) with Draco's ExpertEncoder as 1, 2, 4, 8 parts
// (triangles sorted by centroid along the longest axis, cut into equal runs; seam vertices
// duplicated; one position grid for all parts so seams decode to the same points), one part after
// another and on --threads threads. Prints wall time, the process's peak resident memory during
// each encode (VmHWM, reset before it) and the bytes against one part.
//   bench_draco_parts MODEL.glb [--threads 2] [--repeat 2]
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>

#include "io/gltf/hand_model_glb.h"
#include "tools/handrig/peak_memory.h"

using namespace handrig;
using Clock = std::chrono::steady_clock;

namespace {

template <class T>
void AddAttribute(draco::Mesh& mesh, draco::GeometryAttribute::Type type, int components, draco::DataType data_type,
                  const std::vector<T>& values) {
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, components, data_type, false, draco::DataTypeLength(data_type) * components, 0);
  auto att = std::make_unique<draco::PointAttribute>(ga);
  att->SetIdentityMapping();
  att->Reset(mesh.num_points());
  att->buffer()->Write(0, values.data(), sizeof(T) * values.size());
  mesh.AddAttribute(std::move(att));
}

struct Part {
  std::unique_ptr<draco::Mesh> mesh;
};

// Triangles [t0, t1) of `order` as a mesh of their own.
std::unique_ptr<draco::Mesh> MakePart(const io::ModelMesh& in, const std::vector<uint32_t>& order, size_t t0, size_t t1) {
  std::vector<uint32_t> remap(in.vertex_count(), ~0u), used;
  for (size_t i = t0; i < t1; ++i) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = in.indices[3 * size_t{order[i]} + k];
      if (remap[v] == ~0u) {
        remap[v] = static_cast<uint32_t>(used.size());
        used.push_back(v);
      }
    }
  }
  const size_t m = used.size();
  std::vector<float> p(3 * m), n(3 * m), w(4 * m);
  std::vector<uint8_t> j(4 * m);
  for (size_t i = 0; i < m; ++i) {
    const size_t v = used[i];
    for (int k = 0; k < 3; ++k) p[3 * i + k] = in.positions[3 * v + k], n[3 * i + k] = in.normals[3 * v + k];
    for (int k = 0; k < 4; ++k) w[4 * i + k] = in.weights[4 * v + k], j[4 * i + k] = static_cast<uint8_t>(in.joints[4 * v + k]);
  }
  auto mesh = std::make_unique<draco::Mesh>();
  mesh->set_num_points(static_cast<uint32_t>(m));
  AddAttribute(*mesh, draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, p);
  AddAttribute(*mesh, draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32, n);
  AddAttribute(*mesh, draco::GeometryAttribute::JOINTS, 4, draco::DT_UINT8, j);
  AddAttribute(*mesh, draco::GeometryAttribute::WEIGHTS, 4, draco::DT_FLOAT32, w);
  mesh->SetNumFaces(t1 - t0);
  for (size_t i = t0; i < t1; ++i) {
    const uint32_t* f = &in.indices[3 * size_t{order[i]}];
    mesh->SetFace(draco::FaceIndex(static_cast<uint32_t>(i - t0)),
                  {draco::PointIndex(remap[f[0]]), draco::PointIndex(remap[f[1]]), draco::PointIndex(remap[f[2]])});
  }
  return mesh;
}

size_t Encode(const draco::Mesh& mesh, int position_bits, const float origin[3], float range) {
  draco::ExpertEncoder encoder(mesh);
  encoder.SetAttributeExplicitQuantization(0, position_bits, 3, origin, range);
  encoder.SetAttributeQuantization(1, 10);
  encoder.SetAttributeQuantization(3, 12);
  encoder.SetSpeedOptions(10 - 7, 10 - 7);  // compression level 7, as the writer
  encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  draco::EncoderBuffer buffer;
  if (!encoder.EncodeToBuffer(&buffer).ok()) return 0;
  return buffer.size();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("a rigged model's mesh encoded by Draco in spatial parts: time, memory, bytes");
  std::string path;
  unsigned threads = 2;
  int repeat = 2;
  app.add_option("model", path, "a handrig .glb")->required();
  app.add_option("--threads", threads, "encoding threads of the parallel rows")->check(CLI::Range(1u, 64u));
  app.add_option("--repeat", repeat, "runs per row (the fastest is shown)")->check(CLI::Range(1, 20));
  CLI11_PARSE(app, argc, argv);

  const io::HandModel model = io::ReadHandModelGlb(path);
  const io::ModelMesh& in = model.mesh;
  const size_t n = in.vertex_count(), tris = in.triangle_count();
  std::array<float, 3> lo{in.positions[0], in.positions[1], in.positions[2]}, hi = lo;
  for (size_t v = 0; v < n; ++v) {
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], in.positions[3 * v + k]), hi[k] = std::max(hi[k], in.positions[3 * v + k]);
  }
  int axis = 0;
  for (int k = 1; k < 3; ++k) axis = hi[k] - lo[k] > hi[axis] - lo[axis] ? k : axis;
  const float range = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  int bits = 1;
  while (bits < 30 && 0.5 * range / double((uint64_t{1} << bits) - 1) * std::sqrt(3.0) > 5e-5) ++bits;
  std::vector<uint32_t> order(tris);
  std::iota(order.begin(), order.end(), 0u);
  std::vector<float> key(tris);
  for (size_t t = 0; t < tris; ++t) {
    key[t] = in.positions[3 * size_t{in.indices[3 * t]} + axis] + in.positions[3 * size_t{in.indices[3 * t + 1]} + axis] +
             in.positions[3 * size_t{in.indices[3 * t + 2]} + axis];
  }
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
  std::printf("%s: %zu vertices, %zu triangles, %d position bits\n", path.c_str(), n, tris, bits);
  std::printf("| parts | vertices (seams) | threads | encode s | peak MB during | bytes | vs 1 part |\n|---:|---:|---:|---:|---:|---:|---:|\n");
  size_t one = 0;
  for (const size_t parts : {size_t{1}, size_t{2}, size_t{4}, size_t{8}}) {
    for (const unsigned t : {1u, threads}) {
      if (parts == 1 && t > 1) continue;
      double best = 1e30, peak = 0;
      size_t bytes = 0, vertices = 0;
      for (int r = 0; r < repeat; ++r) {
        cli::TakePeakRssMb();
        const auto t0 = Clock::now();
        std::vector<size_t> sizes(parts), counts(parts);
        std::vector<std::thread> pool;
        std::atomic<size_t> next{0};
        auto worker = [&] {
          // Each part built and encoded by one worker and freed before its next: a worker holds one part at a time.
          for (size_t i; (i = next++) < parts;) {
            auto mesh = MakePart(in, order, tris * i / parts, tris * (i + 1) / parts);
            counts[i] = mesh->num_points();
            sizes[i] = Encode(*mesh, bits, lo.data(), range);
          }
        };
        for (unsigned w = 0; w < t; ++w) pool.emplace_back(worker);
        for (auto& th : pool) th.join();
        best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
        peak = std::max(peak, cli::TakePeakRssMb());
        bytes = std::accumulate(sizes.begin(), sizes.end(), size_t{0});
        vertices = std::accumulate(counts.begin(), counts.end(), size_t{0});
      }
      if (parts == 1) one = bytes;
      std::printf("| %zu | %zu (+%.2f %%) | %u | %.2f | %.0f | %zu | %.3fx |\n", parts, vertices,
                  100.0 * (double(vertices) / double(n) - 1.0), t, best, peak, bytes, double(bytes) / double(one));
    }
  }
  std::printf("(peak: the whole process, the decoded model included: %.0f MB of its arrays)\n",
              (in.positions.size() * 4 + in.normals.size() * 4 + in.weights.size() * 4 + in.joints.size() * 2 +
               in.indices.size() * 4) / 1e6);
  return 0;
}
