// Draco hand-model files against Debian's draco_encoder on the same meshes, in the same run.
//
// For each size: a generated hand scan rigged by RigHand (default; the rig time is reported), or
// with --mesh ellipsoid a noisy, bumpy ellipsoid of hand-like extent (0.2 x 0.1 x 0.04 m, 0.05 mm
// Gaussian noise) with 25 joints and distance-based skin weights, is
//   - written by handrig (EncodeHandModelGlb: POSITION, NORMAL, JOINTS_0, WEIGHTS_0 + skin),
//     read back (DecodeHandModelGlb), and its largest position error measured;
//   - encoded in process by Draco's own encoder with positions + normals only, the same
//     settings (the like-for-like row for the CLI);
//   - written as binary PLY (positions + normals) and given to `draco_encoder` with the same
//     quantisation bits and level, decoded with `draco_decoder`; the CLI's own ms figures are
//     read from its output, and its file is decoded here to measure its position error.
// Ratios are against draco_encoder in the same run. Usage:
//   bench_draco [--sizes 100000,1000000,5000000] [--levels 7] [--repeat 3] [--dir DIR] [--draco-bin /usr/bin]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <draco/compression/decode.h>
#include <draco/compression/expert_encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

#include "core/hand_joints.h"
#include "compute/rig/rig.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/skeleton.h"
#include "io/gltf/vertex_normals.h"
#include "tools/bench/ply_with_normals.h"
#include "tools/synth/generate.h"

using namespace handrig;
namespace fs = std::filesystem;

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// This process's CPU seconds (user + system): the machine is shared, so wall time is noisy.
double ProcessCpu() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// CPU seconds of finished child processes.
double ChildrenCpu() {
  rusage r;
  getrusage(RUSAGE_CHILDREN, &r);
  return double(r.ru_utime.tv_sec + r.ru_stime.tv_sec) + 1e-6 * double(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
}

// Best (smallest) wall and CPU time over `repeat` runs of f.
struct Timing {
  double wall = 1e30, cpu = 1e30;
};
template <typename F>
Timing Time(int repeat, F&& f) {
  Timing best;
  for (int r = 0; r < repeat; ++r) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu = ProcessCpu();
    f();
    best.cpu = std::min(best.cpu, ProcessCpu() - cpu);
    best.wall = std::min(best.wall, Seconds(start));
  }
  return best;
}

// A generated hand scan (tools/synth), rigged from its true landmarks by RigHand with the CPU
// skin-weight job: what `handrig rig -o` stores for a scan of that size.
io::HandModel MakeHandModel(size_t target, double* rig_seconds) {
  synth::HandParams params;
  params.target_vertices = target;
  const synth::GeneratedHand hand = synth::GenerateHand(params);
  RigHandOptions options;
  options.name = "bench hand";
  options.extras_json = R"({"source":"bench hand"})";
  const auto start = std::chrono::steady_clock::now();
  RiggedHand rigged = RigHand(nullptr, hand.mesh, *hand.truth, options);
  *rig_seconds = Seconds(start);
  return std::move(rigged.model);
}

// A closed latitude-longitude ellipsoid with bumps and scanner noise, ~`target` vertices.
io::HandModel MakeModel(size_t target) {
  const size_t rings = std::max<size_t>(4, size_t(std::lround(std::sqrt(target / 2.0))));
  const size_t segments = std::max<size_t>(8, (target - 2) / rings);
  io::HandModel model;
  model.name = "bench";
  io::ModelMesh& mesh = model.mesh;
  mesh.positions.reserve((rings * segments + 2) * 3);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 5e-5);
  const double ax = 0.10, ay = 0.05, az = 0.02;
  auto emit = [&](double theta, double phi) {
    const double bump = 1.0 + 0.03 * std::sin(7 * theta) * std::sin(5 * phi) + 0.01 * std::sin(23 * phi);
    const double x = ax * bump * std::cos(theta), y = ay * bump * std::sin(theta) * std::cos(phi),
                 z = az * bump * std::sin(theta) * std::sin(phi);
    const double len = std::sqrt(x * x + y * y + z * z);
    const double r = noise(rng);
    mesh.positions.insert(mesh.positions.end(),
                          {float(x + r * x / len), float(y + r * y / len), float(z + r * z / len)});
  };
  emit(0.0, 0.0);
  for (size_t i = 0; i < rings; ++i) {
    for (size_t j = 0; j < segments; ++j) emit(M_PI * (i + 1) / (rings + 1), 2 * M_PI * j / segments);
  }
  emit(M_PI, 0.0);
  const uint32_t south = uint32_t(rings * segments + 1);
  auto at = [&](size_t i, size_t j) { return uint32_t(1 + i * segments + j % segments); };
  for (size_t j = 0; j < segments; ++j) {
    mesh.indices.insert(mesh.indices.end(), {0u, at(0, j + 1), at(0, j)});
    mesh.indices.insert(mesh.indices.end(), {south, at(rings - 1, j), at(rings - 1, j + 1)});
  }
  for (size_t i = 0; i + 1 < rings; ++i) {
    for (size_t j = 0; j < segments; ++j) {
      mesh.indices.insert(mesh.indices.end(),
                          {at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i + 1, j)});
    }
  }
  const size_t n = mesh.vertex_count();
  mesh.normals.resize(n * 3);
  io::ComputeVertexNormals(mesh.positions, n, mesh.indices, mesh.normals);

  // 25 joints spread through the volume; weights from inverse squared distance, top 4.
  model.joints.resize(kJointCount);
  std::array<glm::dvec3, kJointCount> p;
  for (int j = 0; j < kJointCount; ++j) {
    p[j] = {ax * (-0.9 + 1.8 * j / (kJointCount - 1)), ay * 0.5 * std::sin(j * 1.3), az * 0.3 * std::cos(j * 0.7)};
    io::ModelJoint& joint = model.joints[j];
    joint.name = std::string(kJointNames[j]);
    joint.parent = kJointParents[j];
    const glm::dvec3 local = joint.parent < 0 ? p[j] : p[j] - p[joint.parent];
    joint.translation = {float(local.x), float(local.y), float(local.z)};
  }
  io::SetInverseBindFromPose(model);
  mesh.joints.resize(n * 4);
  mesh.weights.resize(n * 4);
  for (size_t v = 0; v < n; ++v) {
    const glm::dvec3 q(mesh.positions[v * 3], mesh.positions[v * 3 + 1], mesh.positions[v * 3 + 2]);
    std::array<std::pair<double, int>, kJointCount> w;
    for (int j = 0; j < kJointCount; ++j) w[j] = {1.0 / (glm::dot(q - p[j], q - p[j]) + 1e-6), j};
    std::partial_sort(w.begin(), w.begin() + 4, w.end(), std::greater<>());
    const double sum = w[0].first + w[1].first + w[2].first + w[3].first;
    for (int k = 0; k < 4; ++k) {
      mesh.joints[v * 4 + k] = uint16_t(w[k].second);
      mesh.weights[v * 4 + k] = float(w[k].first / sum);
    }
  }
  model.extras_json = R"({"source":"bench ellipsoid"})";
  return model;
}

// Largest distance from an original vertex to its decoded position. Draco reorders vertices
// and, at 5M vertices on a hand-sized surface, neighbours are closer than twice the error
// bound, so nearest-neighbour pairing would be ambiguous. Instead: Draco decodes every vertex
// to a point of its quantisation grid (origin = per-axis minimum, step = largest extent /
// (2^bits - 1)); each original is rounded to its grid cell, the decoded vertices are binned by
// cell, and the multisets must agree (vertices sharing a cell share a decoded position). An
// original whose cell holds no decoded vertex (rounding at a half step) takes the nearest
// decoded vertex of the 27 neighbouring cells. Returns -1 when the decoded set does not fit.
// A model in parts repeats its seam vertices in each part: the decoded set may be larger, and
// every original still takes one decoded vertex of its cell.
double MaxPositionError(const std::vector<float>& original, const std::vector<float>& decoded, int bits) {
  const size_t n = original.size() / 3, m = decoded.size() / 3;
  if (m < n || n == 0) return -1;
  double lo[3], range = 0;
  for (int c = 0; c < 3; ++c) {
    float mn = original[c], mx = original[c];
    for (size_t v = 0; v < n; ++v) {
      mn = std::min(mn, original[v * 3 + c]);
      mx = std::max(mx, original[v * 3 + c]);
    }
    lo[c] = mn;
    range = std::max(range, double(mx) - double(mn));
  }
  const double step = range / double((1u << bits) - 1);
  auto cell = [&](const float* p, int64_t* out) {
    for (int c = 0; c < 3; ++c) out[c] = std::llround((double(p[c]) - lo[c]) / step);
  };
  auto key = [](const int64_t* q) { return (uint64_t(q[0]) << 42) ^ (uint64_t(q[1]) << 21) ^ uint64_t(q[2]); };
  std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> bins;  // cell -> (a decoded vertex, how many)
  bins.reserve(m);
  for (uint32_t v = 0; v < m; ++v) {
    int64_t q[3];
    cell(&decoded[v * 3], q);
    for (int c = 0; c < 3; ++c) {
      if (std::abs(double(decoded[v * 3 + c]) - (lo[c] + q[c] * step)) > 0.05 * step) return -1;  // not on the grid
    }
    auto [it, inserted] = bins.emplace(key(q), std::make_pair(v, 0u));
    it->second.second++;
  }
  double worst = 0;
  size_t off_cell = 0;
  for (size_t v = 0; v < n; ++v) {
    int64_t q[3];
    cell(&original[v * 3], q);
    const float* o = &original[v * 3];
    auto distance = [&](uint32_t d) {
      const float* p = &decoded[d * 3];
      return std::sqrt(double(o[0] - p[0]) * (o[0] - p[0]) + double(o[1] - p[1]) * (o[1] - p[1]) +
                       double(o[2] - p[2]) * (o[2] - p[2]));
    };
    auto it = bins.find(key(q));
    if (it != bins.end() && it->second.second > 0) {
      it->second.second--;
      worst = std::max(worst, distance(it->second.first));
      continue;
    }
    ++off_cell;
    double best = 1e30;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const int64_t r[3] = {q[0] + dx, q[1] + dy, q[2] + dz};
          auto near = bins.find(key(r));
          if (near != bins.end()) best = std::min(best, distance(near->second.first));
        }
      }
    }
    if (best > 1e29) return -1;
    worst = std::max(worst, best);
  }
  if (off_cell > n / 1000) return -1;  // more than rounding at half steps: the grid guess is wrong
  return worst;
}

struct Cli {
  int exit_code = -1;
  std::string out;
  double wall = 0;
};

Cli Run(const std::string& command) {
  Cli cli;
  const auto start = std::chrono::steady_clock::now();
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) cli.out.append(buffer, n);
  const int status = pclose(pipe);
  cli.wall = Seconds(start);
  cli.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return cli;
}

// "(123 ms to encode)" -> 0.123
double ReportedSeconds(const std::string& text, const char* what) {
  const size_t at = text.find(what);
  if (at == std::string::npos) return -1;
  const size_t open = text.rfind('(', at);
  return open == std::string::npos ? -1 : std::atof(text.c_str() + open + 1) / 1000.0;
}

std::vector<float> DecodeDracoPositions(const std::vector<char>& bytes) {
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  draco::Decoder decoder;
  auto mesh = decoder.DecodeMeshFromBuffer(&buffer);
  std::vector<float> out;
  if (!mesh.ok()) return out;
  const draco::PointAttribute* att = mesh.value()->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  out.resize(mesh.value()->num_points() * 3);
  for (uint32_t p = 0; p < mesh.value()->num_points(); ++p) {
    att->ConvertValue<float>(att->mapped_index(draco::PointIndex(p)), 3, &out[p * 3]);
  }
  return out;
}

std::vector<size_t> ParseList(const char* text) {
  std::vector<size_t> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stoull(item));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<size_t> sizes = {100000, 1000000, 5000000};
  std::vector<size_t> levels = {7};
  fs::path dir = fs::temp_directory_path() / ("handrig-bench-draco-" + std::to_string(getpid()));
  std::string bin = "/usr/bin";
  bool keep = false;
  int repeat = 3;
  std::string shape = "hand";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--mesh" && i + 1 < argc && (std::string(argv[i + 1]) == "hand" || std::string(argv[i + 1]) == "ellipsoid"))
      shape = argv[++i];
    else if (a == "--sizes" && i + 1 < argc)
      sizes = ParseList(argv[++i]);
    else if (a == "--levels" && i + 1 < argc)
      levels = ParseList(argv[++i]);
    else if (a == "--dir" && i + 1 < argc)
      dir = argv[++i], keep = true;
    else if (a == "--draco-bin" && i + 1 < argc)
      bin = argv[++i];
    else if (a == "--repeat" && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(
          stderr,
          "usage: bench_draco [--mesh hand|ellipsoid] [--sizes N,N,...] [--levels L,L,...] [--repeat N] [--dir DIR] "
          "[--draco-bin DIR]\n");
      return 2;
    }
  }
  fs::create_directories(dir);
  const std::string encoder = bin + "/draco_encoder", decoder = bin + "/draco_decoder";
  if (!fs::exists(encoder) || !fs::exists(decoder)) {
    std::fprintf(stderr, "%s or %s not found (Debian package draco)\n", encoder.c_str(), decoder.c_str());
    return 1;
  }

  std::printf(
      "| vertices | level | what | raw MB | compressed MB | ratio | max pos. error (um) | encode CPU s | decode CPU s "
      "| "
      "encode wall s | decode wall s | encode CPU / CLI | decode CPU / CLI | rig wall s |\n");
  std::printf("|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const size_t target : sizes) {
    double rig_seconds = 0;
    const io::HandModel model = shape == "hand" ? MakeHandModel(target, &rig_seconds) : MakeModel(target);
    const size_t n = model.mesh.vertex_count();
    const fs::path ply = dir / ("mesh-" + std::to_string(n) + ".ply");
    bench::WritePlyWithNormals(ply.string(), model.mesh.positions, model.mesh.normals, model.mesh.indices);
    for (const size_t level : levels) {
      io::DracoOptions options;
      options.compression_level = int(level);
      // handrig: the full skinned model.
      io::GlbWriteStats stats;
      std::vector<uint8_t> glb;
      const Timing encode = Time(repeat, [&] { glb = io::EncodeHandModelGlb(model, options, &stats); });
      io::HandModel back;
      const Timing decode = Time(repeat, [&] { back = io::DecodeHandModelGlb(glb, "bench"); });
      const double error = MaxPositionError(model.mesh.positions, back.mesh.positions, stats.position_bits);

      // Draco library, positions + normals, same bits and level: what the CLI encodes.
      draco::Mesh mesh;
      mesh.set_num_points(uint32_t(n));
      for (const auto type : {draco::GeometryAttribute::POSITION, draco::GeometryAttribute::NORMAL}) {
        draco::GeometryAttribute ga;
        ga.Init(type, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
        auto att = std::make_unique<draco::PointAttribute>(ga);
        att->SetIdentityMapping();
        att->Reset(n);
        att->buffer()->Write(
            0, type == draco::GeometryAttribute::POSITION ? model.mesh.positions.data() : model.mesh.normals.data(),
            n * 12);
        mesh.AddAttribute(std::move(att));
      }
      mesh.SetNumFaces(model.mesh.triangle_count());
      for (size_t t = 0; t < model.mesh.triangle_count(); ++t) {
        mesh.SetFace(draco::FaceIndex(uint32_t(t)),
                     {draco::PointIndex(model.mesh.indices[t * 3]), draco::PointIndex(model.mesh.indices[t * 3 + 1]),
                      draco::PointIndex(model.mesh.indices[t * 3 + 2])});
      }
      std::vector<char> lib_bytes;
      const Timing lib_encode = Time(repeat, [&] {
        draco::ExpertEncoder expert(mesh);
        expert.SetSpeedOptions(10 - int(level), 10 - int(level));
        expert.SetAttributeQuantization(0, stats.position_bits);
        expert.SetAttributeQuantization(1, options.normal_bits);
        draco::EncoderBuffer lib_buffer;
        if (!expert.EncodeToBuffer(&lib_buffer).ok()) std::abort();
        lib_bytes.assign(lib_buffer.data(), lib_buffer.data() + lib_buffer.size());
      });
      std::vector<float> lib_positions;
      const Timing lib_decode = Time(repeat, [&] { lib_positions = DecodeDracoPositions(lib_bytes); });
      const double lib_error = MaxPositionError(model.mesh.positions, lib_positions, stats.position_bits);

      // draco_encoder / draco_decoder on the PLY.
      const fs::path drc = dir / ("mesh-" + std::to_string(n) + ".drc");
      double cli_encode = 1e30, cli_decode = 1e30, cli_encode_cpu = 1e30, cli_decode_cpu = 1e30;
      double cli_encode_wall = 1e30, cli_decode_wall = 1e30;
      for (int r = 0; r < repeat; ++r) {
        double cpu = ChildrenCpu();
        const Cli enc = Run("'" + encoder + "' -i '" + ply.string() + "' -o '" + drc.string() + "' -qp " +
                            std::to_string(stats.position_bits) + " -qn " + std::to_string(options.normal_bits) +
                            " -cl " + std::to_string(level));
        cli_encode_cpu = std::min(cli_encode_cpu, ChildrenCpu() - cpu);
        cpu = ChildrenCpu();
        const Cli dec = Run("'" + decoder + "' -i '" + drc.string() + "' -o '" + (dir / "decoded.ply").string() + "'");
        cli_decode_cpu = std::min(cli_decode_cpu, ChildrenCpu() - cpu);
        if (enc.exit_code != 0 || dec.exit_code != 0) {
          std::fprintf(stderr, "draco_encoder/decoder failed:\n%s\n%s\n", enc.out.c_str(), dec.out.c_str());
          return 1;
        }
        cli_encode_wall = std::min(cli_encode_wall, enc.wall);
        cli_decode_wall = std::min(cli_decode_wall, dec.wall);
        cli_encode = std::min(cli_encode, ReportedSeconds(enc.out, "ms to encode"));
        cli_decode = std::min(cli_decode, ReportedSeconds(dec.out, "ms to decode"));
      }
      std::ifstream drc_in(drc, std::ios::binary);
      const std::vector<char> cli_bytes((std::istreambuf_iterator<char>(drc_in)), std::istreambuf_iterator<char>());
      const double cli_error =
          MaxPositionError(model.mesh.positions, DecodeDracoPositions(cli_bytes), stats.position_bits);

      const double raw_pn = double(n) * 24 + double(model.mesh.indices.size()) * 4;  // float3 x2 + u32 indices
      // Ratios are CPU against CPU: the machine is shared, so wall times (and the CLI's own
      // wall-clock "ms to encode") swing with other load.
      auto row = [&](const std::string& what, double raw, double compressed, double err, Timing enc_t, Timing dec_t,
                     double rig = 0) {
        char rig_text[32] = "-";
        if (rig > 0) std::snprintf(rig_text, sizeof rig_text, "%.2f", rig);
        std::printf("| %zu | %zu | %s | %.2f | %.3f | %.1f | %.1f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %s |\n", n,
                    level, what.c_str(), raw / 1e6, compressed / 1e6, raw / compressed, err * 1e6, enc_t.cpu, dec_t.cpu,
                    enc_t.wall, dec_t.wall, enc_t.cpu / cli_encode_cpu, dec_t.cpu / cli_decode_cpu, rig_text);
      };
      row("handrig .glb: skinned (POSITION, NORMAL, JOINTS_0, WEIGHTS_0)", double(stats.raw_bytes), double(glb.size()),
          error, encode, decode, rig_seconds);
      row("Draco library: positions + normals", raw_pn, double(lib_bytes.size()), lib_error, lib_encode, lib_decode);
      char cli[160];
      std::snprintf(cli, sizeof cli,
                    "draco_encoder / draco_decoder: positions + normals, -qp %d -qn %d -cl %zu (own: %.2f s / %.2f s)",
                    stats.position_bits, options.normal_bits, level, cli_encode, cli_decode);
      row(cli, raw_pn, double(cli_bytes.size()), cli_error, {cli_encode_wall, cli_encode_cpu},
          {cli_decode_wall, cli_decode_cpu});
      std::fflush(stdout);
    }
    fs::remove(ply);
  }
  std::printf(
      "\nraw: the same data as plain glTF buffers (handrig) or float32 arrays + u32 indices. error: largest distance "
      "from an "
      "original vertex to its decoded position (bound %g um). Times: best of %d. handrig's include validation, weight "
      "canonicalisation and the JSON rewrite (decode: all checks). The CLI rows' CPU and wall are whole processes "
      "(PLY read / .drc read + PLY write included); 'own' is what the tools print (wall clock, coding only). "
      "Ratios: CPU s / the CLI process's CPU s.\n",
      5e-5 * 1e6, repeat);
  if (!keep) fs::remove_all(dir);
  return 0;
}
