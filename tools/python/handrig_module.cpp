// The Python module `handrig`: the core jobs over NumPy arrays (load a scan, find its landmarks,
// rig it into a model file, read a model back), each a plain function returning a dict of arrays.
// It runs the handrig command's own pipeline (handrig_app: tools/app/rig_pipeline.h) on the same
// devices (device= as --device); C++ errors arrive as Python exceptions carrying their message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "core/keypoints.h"
#include "compute/landmark_finder.h"
#include "compute/rig/rig_error.h"
#include "engine/context.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/model_error.h"
#include "io/mesh/mesh_io.h"
#include "io/mesh/validate_mesh.h"
#include "io/report/report.h"
#include "tools/app/device.h"
#include "tools/app/rig_pipeline.h"
#include "core/atomic_file.h"

namespace py = pybind11;

namespace handrig::python {

namespace {

// A (shape) array of T holding a copy of data.
template <class T>
py::array_t<T> Array(const T* data, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  if (a.size() > 0) std::memcpy(a.mutable_data(), data, sizeof(T) * size_t(a.size()));
  return a;
}

py::array_t<double> Point(const glm::dvec3& p) { return Array(&p.x, {3}); }

std::string PathArg(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

bool IsPath(const py::handle& obj) {
  return py::isinstance<py::str>(obj) || py::isinstance(obj, py::module_::import("os").attr("PathLike"));
}

std::string Shape(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string DtypeName(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

// An (N, 3) array of `what`, or ValueError/TypeError naming the argument and what it got.
py::array Nx3(const py::handle& obj, const char* what) {
  py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(std::string(what) + ": expected an (N, 3) NumPy array, got " +
                               py::str(py::type::of(obj)).cast<std::string>());
  if (a.ndim() != 2 || a.shape(1) != 3) {
    throw py::value_error(std::string(what) + ": expected an (N, 3) array, got shape " + Shape(a));
  }
  return a;
}

// The scan as handrig's Mesh: a file, a dict with "positions" and "triangles", or the two arrays.
// Positions of any real or integer dtype (as float32), triangles of any integer dtype (as uint32);
// ValidateMesh then refuses NaNs, infinities and indices out of range, as the file readers do.
// name: the scan's name in errors, the model's name and extras "source" (the CLI's file name);
// none = a dict's "path" (load_mesh's), else "mesh".
app::LoadedScan ScanArg(const py::object& mesh, const py::object& triangles, const py::object& name_obj) {
  if (IsPath(mesh)) {
    if (!triangles.is_none()) throw py::type_error("triangles: give them only with a positions array, not with a file");
    const std::string path = PathArg(mesh);
    py::gil_scoped_release release;
    return app::LoadScan(path);
  }
  py::object positions_obj = mesh, triangles_obj = triangles;
  std::string name = name_obj.is_none() ? "mesh" : PathArg(name_obj);
  std::string format = "numpy";
  if (py::isinstance<py::dict>(mesh)) {
    const py::dict d = mesh.cast<py::dict>();
    if (!d.contains("positions") || !d.contains("triangles")) {
      throw py::value_error("mesh: a dict needs \"positions\" (N, 3) and \"triangles\" (M, 3), as load_mesh returns");
    }
    if (!triangles.is_none()) throw py::type_error("triangles: the mesh dict has its own");
    positions_obj = d["positions"];
    triangles_obj = d["triangles"];
    if (name_obj.is_none() && d.contains("path")) name = PathArg(d["path"]);
    if (d.contains("format")) format = py::str(d["format"]).cast<std::string>();
  } else if (triangles.is_none()) {
    throw py::type_error("mesh: expected a file path, a dict with \"positions\" and \"triangles\", or positions and triangles arrays");
  }
  const py::array p = Nx3(positions_obj, "positions");
  const char pk = p.dtype().kind();
  if (pk != 'f' && pk != 'i' && pk != 'u') {
    throw py::type_error("positions: expected a float array, got dtype " + DtypeName(p));
  }
  const py::array t = Nx3(triangles_obj, "triangles");
  const char tk = t.dtype().kind();
  if (tk != 'i' && tk != 'u') throw py::type_error("triangles: expected an integer array, got dtype " + DtypeName(t));

  app::LoadedScan scan;
  scan.path = name;
  scan.read.format = format;
  const auto pf = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(p);
  scan.mesh.positions.assign(pf.data(), pf.data() + pf.size());
  if (t.dtype().is(py::dtype::of<uint32_t>())) {
    // load_mesh's own: copied as they are (ValidateMesh checks the range).
    const auto tu = py::array_t<uint32_t, py::array::c_style | py::array::forcecast>::ensure(t);
    scan.mesh.indices.assign(tu.data(), tu.data() + tu.size());
  } else {
    const auto ti = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(t);
    scan.mesh.indices.resize(size_t(ti.size()));
    const int64_t* idx = ti.data();
    for (size_t i = 0; i < scan.mesh.indices.size(); ++i) {
      // uint64 values past int64's range wrap negative in the cast: refused here as well.
      if (idx[i] < 0 || idx[i] > int64_t(std::numeric_limits<uint32_t>::max())) {
        throw py::value_error("triangles: index " + std::to_string(idx[i]) + " in triangle " + std::to_string(i / 3) +
                              " is not a vertex index");
      }
      scan.mesh.indices[i] = uint32_t(idx[i]);
    }
  }
  scan.read.file_vertex_count = scan.mesh.vertex_count();
  scan.read.file_face_count = scan.mesh.triangle_count();
  io::ValidateMesh(scan.mesh, name);
  if (scan.mesh.triangle_count() == 0) {
    throw HandError(name + " has no triangles: handrig needs a triangle mesh (a scan's surface), not a point cloud");
  }
  return scan;
}

template <class E>
E Choice(const std::string& what, const std::string& value, std::initializer_list<std::pair<const char*, E>> choices) {
  std::string names;
  for (const auto& [name, e] : choices) {
    if (value == name) return e;
    names += std::string(names.empty() ? "" : ", ") + name;
  }
  throw py::value_error(what + "=\"" + value + "\" is unknown: expected one of " + names);
}

// The CLI's --mode, --frame, --units and --hand.
LandmarkOptions LandmarkArgs(const std::string& mode, const std::string& frame, const std::string& units,
                             const std::string& hand) {
  LandmarkOptions o;
  o.mode = Choice<LandmarkMode>("mode", mode, {{"default", LandmarkMode::Default}, {"paper", LandmarkMode::Paper}});
  o.frame = Choice<FrameChoice>("frame", frame, {{"auto", FrameChoice::Auto}, {"paper", FrameChoice::Paper}});
  o.units = Choice<std::optional<Units>>(
      "units", units, {{"auto", std::nullopt}, {"mm", Units::Millimetres}, {"cm", Units::Centimetres}, {"m", Units::Metres}});
  o.hand = Choice<std::optional<Handedness>>("hand", hand,
                                             {{"auto", std::nullopt}, {"left", Handedness::Left}, {"right", Handedness::Right}});
  return o;
}

KeypointConvention KeypointArg(const std::string& keypoints) {
  const auto k = KeypointConventionByName(keypoints);
  if (!k) throw py::value_error("keypoints=\"" + keypoints + "\" is unknown: expected one of webxr, openxr, 21");
  return *k;
}

// The device the CLI's --device picks ("auto", "cpu" for the CPU references, an index or a name
// part) and a finder on it, opened on first use and kept: opening lavapipe and its pipelines
// costs about 100 ms a call. Closed at interpreter exit (atexit), while Python and the Vulkan
// loader are still whole. One call at a time per device (the finder is not reentrant).
struct Device {
  std::unique_ptr<engine::Context> ctx;
  std::unique_ptr<LandmarkFinder> finder;
  std::mutex busy;
};

std::mutex devices_mutex;
std::map<std::string, std::unique_ptr<Device>> devices;

Device& OpenDevice(const std::string& device) {
  std::lock_guard lock(devices_mutex);
  std::unique_ptr<Device>& d = devices[device];
  if (!d) {
    auto opened = std::make_unique<Device>();
    try {
      opened->ctx = app::OpenDevice({.device = device});  // nothing kept when it throws
    } catch (const engine::VulkanError& e) {
      // The CLI's advice in Python's words.
      std::string message = e.what();
      const std::string cli_hint = "(or run with --device cpu)";
      if (const size_t at = message.rfind(cli_hint); at != std::string::npos) message.replace(at, cli_hint.size(), "(or pass device='cpu')");
      throw engine::VulkanError(message);
    }
    opened->finder = std::make_unique<LandmarkFinder>(opened->ctx.get());
    d = std::move(opened);
  }
  return *d;
}

void CloseDevices() {
  std::lock_guard lock(devices_mutex);
  for (auto& [name, d] : devices) {
    if (!d) continue;
    std::lock_guard wait(d->busy);  // a call in flight (a daemon thread's) ends first
    d->finder.reset();              // its pipelines before their device
    d->ctx.reset();
  }
  devices.clear();
}

// What the validation layers (HANDRIG_VALIDATION=1) said during one call: the messages after `since`.
std::vector<std::string> ValidationSince(const Device& d, size_t since) {
  if (!d.ctx) return {};
  const std::vector<std::string> all = d.ctx->validation_messages();
  return {all.begin() + std::ptrdiff_t(std::min(since, all.size())), all.end()};
}

// `run(device)` without the GIL, one call at a time per device; what the validation layers said
// during it into `validation`.
template <class F>
auto OnDevice(const std::string& device, std::vector<std::string>* validation, F&& run) {
  py::gil_scoped_release release;
  Device& d = OpenDevice(device);
  std::lock_guard lock(d.busy);
  const size_t before = d.ctx ? d.ctx->validation_messages().size() : 0;
  auto result = run(d);
  *validation = ValidationSince(d, before);
  return result;
}

py::dict LandmarksDict(const LandmarkResult& result, KeypointConvention keypoints) {
  const HandLandmarks& l = result.landmarks;
  const LandmarkDiagnostics& d = result.diagnostics;
  py::dict out;
  py::dict joints, tips, roots, sources, uncertainty, measurements, timings;
  const std::array<const char*, kJointCount> from = app::JointSources(d);
  for (int j = 0; j < kJointCount; ++j) {
    const std::string name(kJointNames[j]);
    joints[name.c_str()] = Point(l.joints[j]);
    sources[name.c_str()] = from[j];
    uncertainty[name.c_str()] = d.uncertainty_mm[j];
  }
  for (int f = 0; f < kFingerCount; ++f) {
    const std::string name(kFingerNames[f]);
    tips[name.c_str()] = Point(l.fingers[f].tip);
    const glm::dvec3 r[2] = {l.fingers[f].roots[0], l.fingers[f].roots[1]};
    roots[name.c_str()] = Array(&r[0].x, {2, 3});
  }
  for (const auto& [name, mm] : l.measurements_mm) measurements[name.c_str()] = mm;
  for (const auto& [name, ms] : d.timings_ms) timings[name.c_str()] = ms;
  out["joints"] = joints;
  out["joint_positions"] = Array(&l.joints[0].x, {kJointCount, 3});
  out["tips"] = tips;
  out["roots"] = roots;
  out["hand"] = l.hand == Handedness::Right ? "right" : "left";
  out["units"] = UnitsName(l.units);
  out["measurements_mm"] = measurements;
  // glm is column-major: the transpose of its memory is the matrix as NumPy indexes it.
  out["to_paper_frame"] = Array(&l.to_paper_frame[0][0], {4, 4}).attr("T").attr("copy")();
  out["sources"] = sources;
  out["uncertainty_mm"] = uncertainty;
  out["device"] = d.device;
  out["notes"] = d.notes;
  out["timings_ms"] = timings;
  if (keypoints != KeypointConvention::WebXR) {
    const std::vector<glm::dvec3> points = KeypointPositions(keypoints, l.joints);
    py::list names;
    for (const auto& n : KeypointNames(keypoints)) names.append(std::string(n));
    py::dict k;
    k["convention"] = std::string(KeypointConventionName(keypoints));
    k["names"] = names;
    k["points"] = Array(&points[0].x, {py::ssize_t(points.size()), 3});
    out["keypoints"] = k;
  }
  return out;
}

py::dict LoadMesh(const py::object& path_obj) {
  const std::string path = PathArg(path_obj);
  io::Mesh mesh;
  io::MeshReadReport read;
  {
    py::gil_scoped_release release;
    mesh = io::LoadMesh(path, &read);
  }
  py::dict out;
  out["path"] = path;
  out["positions"] = Array(mesh.positions.data(), {py::ssize_t(mesh.vertex_count()), 3});
  out["triangles"] = Array(mesh.indices.data(), {py::ssize_t(mesh.triangle_count()), 3});
  out["format"] = read.format;
  out["file_vertex_count"] = read.file_vertex_count;
  out["file_face_count"] = read.file_face_count;
  out["polygons_triangulated"] = read.polygons_triangulated;
  out["degenerate_triangles_dropped"] = read.degenerate_triangles_dropped;
  out["welded_corners"] = read.welded_corners;
  return out;
}

py::dict FindLandmarks(const py::object& mesh, const py::object& triangles, const std::string& mode,
                       const std::string& frame, const std::string& units, const std::string& hand,
                       const std::string& keypoints, const std::string& device) {
  const LandmarkOptions options = LandmarkArgs(mode, frame, units, hand);
  const KeypointConvention convention = KeypointArg(keypoints);
  const app::LoadedScan scan = ScanArg(mesh, triangles, py::none());
  std::vector<std::string> validation;
  const LandmarkResult result = OnDevice(device, &validation, [&](Device& d) {
    return d.finder->Find(scan.mesh.positions, scan.mesh.indices, options);
  });
  py::dict out = LandmarksDict(result, convention);
  out["validation_messages"] = validation;  // under HANDRIG_VALIDATION=1: what the layers said (the tests want none)
  return out;
}

py::dict Rig(const py::object& mesh, const py::object& output, const py::object& triangles, const py::object& report,
             const py::object& figures, const std::string& skeleton, size_t target_vertices, const std::string& weights,
             const std::string& compression, const std::string& keypoints, const std::string& mode,
             const std::string& frame, const std::string& units, const std::string& hand, const std::string& device,
             const py::object& name) {
  app::RigRequest request;
  request.landmarks = LandmarkArgs(mode, frame, units, hand);
  request.keypoints = KeypointArg(keypoints);
  request.skeleton = Choice<std::string>("skeleton", skeleton, {{"nested", "nested"}, {"webxr", "webxr"}});
  request.weights = Choice<std::string>("weights", weights, {{"auto", "auto"}, {"gpu", "gpu"}, {"cpu", "cpu"}});
  request.compress = Choice<bool>("compression", compression, {{"draco", true}, {"none", false}});
  if (target_vertices != 0 && target_vertices < 1000) {
    throw py::value_error("target_vertices=" + std::to_string(target_vertices) + ": expected 0 (no playback copy) or at least 1000");
  }
  request.target_vertices = target_vertices;
  request.model = PathArg(output);
  if (!report.is_none()) request.report = PathArg(report);
  if (!figures.is_none()) request.figures = PathArg(figures);
  const app::LoadedScan scan = ScanArg(mesh, triangles, name);
  request.scan = scan.path;
  std::vector<std::string> validation;
  const app::RigResult result = OnDevice(device, &validation, [&](Device& d) {
    return app::RigLoadedScan(scan, request, d.ctx.get(), *d.finder);
  });
  py::dict out;
  out["validation_messages"] = validation;
  out["written"] = result.written;
  out["landmarks"] = LandmarksDict(result.landmarks, request.keypoints);
  const io::GlbWriteStats& m = result.model_stats;
  py::dict model;
  model["vertices"] = m.vertex_count;
  model["triangles"] = m.triangle_count;
  model["file_bytes"] = m.file_bytes;
  model["raw_bytes"] = m.raw_bytes;
  model["draco"] = request.compress;
  if (request.compress) model["position_error_bound_mm"] = m.position_error_bound * 1e3;
  out["model"] = model;
  if (target_vertices > 0) {
    py::dict p;
    p["vertices"] = result.playback_stats.vertex_count;
    p["triangles"] = result.playback_stats.triangle_count;
    p["file_bytes"] = result.playback_stats.file_bytes;
    out["playback"] = p;
  }
  py::dict timings;
  for (const auto& [stage, ms] : result.timings_ms) timings[stage.c_str()] = ms;
  out["timings_ms"] = timings;
  return out;
}

py::dict ReadModel(const py::object& path_obj) {
  const std::string path = PathArg(path_obj);
  io::HandModel model;
  io::GlbFileInfo info;
  {
    py::gil_scoped_release release;
    model = io::ReadHandModelGlb(path, &info);
  }
  const io::ModelMesh& mesh = model.mesh;
  const py::ssize_t n = py::ssize_t(mesh.vertex_count()), joints = py::ssize_t(model.joints.size());
  py::dict out;
  out["name"] = model.name;
  out["layout"] = model.layout == io::SkeletonLayout::WebXR ? "webxr" : "nested";
  out["positions"] = Array(mesh.positions.data(), {n, 3});
  out["normals"] = Array(mesh.normals.data(), {py::ssize_t(mesh.normals.size() / 3), 3});
  out["triangles"] = Array(mesh.indices.data(), {py::ssize_t(mesh.triangle_count()), 3});
  out["joints"] = Array(mesh.joints.data(), {n, 4});
  out["weights"] = Array(mesh.weights.data(), {n, 4});
  // The skeleton: names and parents in skin order (WebXR order), local transforms, and the rest
  // pose in model space (metres): each joint's local transforms composed up to the scene.
  py::list names;
  const size_t count = model.joints.size();
  std::vector<int32_t> parents(count);
  std::vector<float> translations, rotations, inverse_bind, rest(count * 3);
  std::vector<glm::dmat4> world(count);
  std::vector<bool> done(count, false);
  const auto world_of = [&](auto&& self, size_t j, size_t depth) -> glm::dmat4 {
    if (done[j]) return world[j];
    const io::ModelJoint& joint = model.joints[j];
    const glm::dquat q(joint.rotation[3], joint.rotation[0], joint.rotation[1], joint.rotation[2]);
    glm::dmat4 local = glm::mat4_cast(q);
    local[3] = glm::dvec4(joint.translation[0], joint.translation[1], joint.translation[2], 1.0);
    // The reader gives a tree (parents are ancestors in the file); depth guards a cycle all the same.
    const bool has_parent = joint.parent >= 0 && size_t(joint.parent) < count && depth < count;
    world[j] = has_parent ? self(self, size_t(joint.parent), depth + 1) * local : local;
    done[j] = true;
    return world[j];
  };
  for (size_t j = 0; j < count; ++j) {
    const io::ModelJoint& joint = model.joints[j];
    names.append(joint.name);
    parents[j] = joint.parent;
    translations.insert(translations.end(), joint.translation.begin(), joint.translation.end());
    rotations.insert(rotations.end(), joint.rotation.begin(), joint.rotation.end());
    // Column-major in glTF: stored transposed, so NumPy's [row, col] reads the matrix.
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) inverse_bind.push_back(joint.inverse_bind[size_t(c * 4 + r)]);
    }
    const glm::dmat4 w = world_of(world_of, j, 0);
    for (int k = 0; k < 3; ++k) rest[j * 3 + size_t(k)] = float(w[3][k]);
  }
  out["joint_names"] = names;
  out["parents"] = Array(parents.data(), {joints});
  out["translations"] = Array(translations.data(), {joints, 3});
  out["rotations"] = Array(rotations.data(), {joints, 4});
  out["inverse_bind_matrices"] = Array(inverse_bind.data(), {joints, 4, 4});
  out["rest_positions"] = Array(rest.data(), {joints, 3});
  out["extras"] = py::module_::import("json").attr("loads")(model.extras_json);
  py::dict file;
  file["file_bytes"] = info.file_bytes;
  file["draco"] = info.draco;
  file["generator"] = info.generator;
  out["file"] = file;
  return out;
}

}  // namespace

}  // namespace handrig::python

PYBIND11_MODULE(handrig, m) {
  using namespace handrig::python;
  using namespace pybind11::literals;
  m.doc() = "handrig: a dense 3-D hand scan -> landmarks -> rigged personal hand model (glTF), on the handrig "
            "command's pipeline. Points are in the scan's own coordinates and units; models in metres.";
  m.attr("__version__") = HANDRIG_VERSION;
  // The library's progress lines are the CLI's; a Python caller gets the results instead.
  spdlog::set_level(spdlog::level::warn);
  py::module_::import("atexit").attr("register")(py::cpp_function([] {
    py::gil_scoped_release release;  // a call still running on another thread finishes first
    CloseDevices();
  }));

  // The C++ errors, by kind; each carries the C++ message.
  py::register_exception<handrig::io::FormatError>(m, "FormatError", PyExc_ValueError);
  py::register_exception<handrig::HandError>(m, "HandError", PyExc_ValueError);
  py::register_exception<handrig::RigError>(m, "RigError", PyExc_ValueError);
  py::register_exception<handrig::io::ModelError>(m, "ModelError", PyExc_ValueError);
  py::register_exception<handrig::engine::VulkanError>(m, "DeviceError", PyExc_RuntimeError);
  py::register_exception<handrig::io::ReportError>(m, "ReportError", PyExc_ValueError);
  py::register_exception<handrig::util::AtomicWriteError>(m, "WriteError", PyExc_OSError);

  m.def("load_mesh", &LoadMesh, "path"_a,
        "Reads a scan (PLY, OBJ, STL) as handrig does: {'positions': (N, 3) float32, 'triangles': (M, 3) uint32, "
        "'path', 'format', and what the reader saw}. Raises FormatError.");
  m.def("find_landmarks", &FindLandmarks, "mesh"_a, "triangles"_a = py::none(), py::kw_only(), "mode"_a = "default",
        "frame"_a = "auto", "units"_a = "auto", "hand"_a = "auto", "keypoints"_a = "webxr", "device"_a = "auto",
        "The landmarks of a hand scan, as `handrig rig --report` finds them. mesh: a load_mesh dict, a file path, "
        "or (N, 3) positions with triangles=(M, 3). Returns {'joints': {WebXR name: (3,)}, 'joint_positions': "
        "(25, 3), 'tips', 'roots', 'hand', 'units', 'measurements_mm', 'to_paper_frame', 'sources', "
        "'uncertainty_mm', 'device', 'notes', 'timings_ms'} (and 'keypoints' for keypoints='openxr' or '21'). "
        "device: 'auto', 'cpu' (the CPU references), or a Vulkan device index or name part, as --device. "
        "Raises HandError (not a hand), FormatError (NaNs, bad indices), ValueError/TypeError (shapes, dtypes), "
        "DeviceError.");
  m.def("rig", &Rig, "mesh"_a, "output"_a, py::kw_only(), "triangles"_a = py::none(), "report"_a = py::none(),
        "figures"_a = py::none(), "skeleton"_a = "nested", "target_vertices"_a = 0, "weights"_a = "auto",
        "compression"_a = "draco", "keypoints"_a = "webxr", "mode"_a = "default", "frame"_a = "auto",
        "units"_a = "auto", "hand"_a = "auto", "device"_a = "auto", "name"_a = py::none(),
        "Rigs a hand scan and writes its model (.glb) as `handrig rig SCAN -o OUTPUT` does (report= and figures= as "
        "--report and --figures; the other options as the CLI's). mesh as for find_landmarks; name: the model's "
        "name and extras 'source' (default: a load_mesh dict's path, else 'mesh'). Returns {'written', 'landmarks', 'model', 'timings_ms'}.");
  m.def("read_model", &ReadModel, "path"_a,
        "Reads a hand model (.glb, Draco or plain): {'positions', 'normals' (N, 3), 'triangles' (M, 3), 'joints' "
        "(N, 4) uint16, 'weights' (N, 4), 'joint_names' (the 25 WebXR names), 'parents', 'translations', "
        "'rotations' (x, y, z, w), 'inverse_bind_matrices' (25, 4, 4), 'rest_positions' (25, 3; metres), "
        "'extras' (the landmarks report), 'name', 'layout', 'file'}. Raises ModelError.");
}
