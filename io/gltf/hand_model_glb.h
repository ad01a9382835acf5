// The personal hand model file: glTF 2.0 binary (.glb) with KHR_draco_mesh_compression, or
// with plain glTF buffers (DracoOptions::compress = false; `--compression none`, for importers
// without Draco): same nodes, skin, extras.
//
// Written with Draco's scene support (draco::Scene + draco::GltfEncoder); handrig then rewrites
// the GLB's JSON chunk for what Draco cannot express: asset.generator, the scene's name and
// HandModel::extras_json as the extras of the scene (`scenes[scene].extras`).
//
// File layout: scene -> one root node (named after the model, identity transform) whose
// children are the skinned mesh node ("<name>-mesh") and the joint nodes: either the wrist,
// with each finger chain nested below it (SkeletonLayout::Nested), or all 25 joints as
// siblings (SkeletonLayout::WebXR, as the WebXR reference hands that three.js's
// XRHandMeshModel drives by copying hand-space joint poses into the bones). Hand space is
// the root node's frame. Units: metres. The mesh is one primitive, or for a mesh above
// DracoOptions::max_part_vertices several (slabs of it, each its own Draco stream, all on one
// position grid, seam vertices repeated in each slab, encoded in parallel); readers merge them
// (as this one does).
//
// extras (HandModel::extras_json, a JSON object; other keys pass through untouched): handrig
// stores the landmarks report of io/report there plus the scan's name, and `handrig inspect`
// prints these keys when present: "source" (scan file name), "units" ("mm", "cm" or "m", of the
// points below), "hand" ("right"/"left"), "joints" ({WebXR joint name: [x, y, z]}), "fingers"
// ({"thumb".."little": {"tip": [x, y, z], "roots": [[x, y, z], [x, y, z]]}}), "measurements_mm"
// ({name: millimetres}).
//
// Reading does not use Draco's glTF reader (tinygltf in Draco 1.5.5 crashes on some malformed
// files, e.g. one without an "accessors" array): handrig checks the container and the JSON
// itself and decodes each Draco stream with Draco's mesh decoder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/hand_model.h"
#include "io/gltf/model_error.h"

namespace handrig::io {

struct DracoOptions {
  bool compress = true;              // false: plain glTF buffers, no KHR_draco_mesh_compression
  double max_position_error = 5e-5;  // metres, bound on |decoded - original|: sets the POSITION bits (bounding box)
  int normal_bits = 8;               // NORMAL quantisation (octahedral), 1..30; 8 keeps normals within 1 degree
  int weight_bits = 11;              // WEIGHTS_0 quantisation, 11..30 (fewer cannot keep sums within 1e-3)
  int compression_level = 7;         // Draco 0 (fastest, sequential coding) .. 10 (smallest, slowest)
  size_t max_part_vertices = 625'000;  // a larger compressed mesh is stored as several primitives (slabs on one
                                       // position grid), each its own Draco stream: Draco's encoder holds ~500
                                       // bytes per vertex of what it encodes; 0: always one primitive
  unsigned encode_threads = 0;         // parts encoded at once (0: one per core); memory ~ threads x part
  bool one_connectivity = true;        // every attribute coded along the positions' connectivity (Draco's
                                       // split_mesh_on_seams; handrig's meshes have no attribute seams):
                                       // false is Draco's default below speed 6, a corner table per attribute
};

// Most primitives a model is split into (larger parts beyond this).
inline constexpr size_t kMaxParts = 16;

// What one write produced.
struct GlbWriteStats {
  int position_bits = 0;            // POSITION quantisation chosen from the bounding box (0: not compressed)
  double position_error_bound = 0;  // metres: worst-case position error of those bits (0: not compressed)
  size_t vertex_count = 0;          // vertices written
  size_t triangle_count = 0;        // triangles written
  size_t raw_bytes = 0;             // mesh attributes + indices as plain glTF buffers would store them
  size_t draco_bytes = 0;           // the Draco stream (0: not compressed)
  size_t file_bytes = 0;            // the whole .glb
  double encode_seconds = 0;        // Draco/glTF encoding, JSON rewrite included
};

// Encodes `model` as a .glb in memory. Joints must be the 25 WebXR joints in WebXR order
// (core/hand_joints.h) with consistent parents; the file layout is model.layout whatever the
// joints' parents are. Empty normals are computed; weights are canonicalised (see
// skin_weights.h) and renormalised. Throws ModelError naming the problem (and vertex/joint),
// also for a mesh larger than kMaxModelExtent (positions not in metres).
std::vector<uint8_t> EncodeHandModelGlb(const HandModel& model, const DracoOptions& options = {},
                                        GlbWriteStats* stats = nullptr);

// Largest bounding-box extent the writer accepts, metres: a hand with forearm is well below it,
// a scan in millimetres passed as metres (a 180 m hand) is far above.
inline constexpr double kMaxModelExtent = 2.0;

// EncodeHandModelGlb, then an atomic write (temporary file in the same folder + rename).
GlbWriteStats WriteHandModelGlb(const std::string& path, const HandModel& model, const DracoOptions& options = {});

// One vertex attribute (or the indices) of the skinned primitive, as the file stores it.
struct GlbAttributeInfo {
  std::string name;            // "POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0" or "indices"
  std::string type;            // accessor type: "VEC3", "VEC4", "SCALAR"
  int component_type = 0;      // glTF component type: 5121 u8, 5123 u16, 5125 u32, 5126 float
  size_t count = 0;            // elements
  size_t raw_bytes = 0;        // count * element size: what a plain glTF buffer holds
  long long draco_bytes = -1;  // bytes of its Draco attribute group, -1 when not Draco or unknown
  std::string draco_group;     // attributes Draco coded together with it ("NORMAL+JOINTS_0"); empty if alone
};

// What is inside a .glb besides the model: sizes and how they are coded.
struct GlbFileInfo {
  size_t file_bytes = 0;                     // the whole file
  size_t json_bytes = 0;                     // the JSON chunk
  size_t bin_bytes = 0;                      // the BIN chunk
  std::string generator;                     // asset.generator
  bool draco = false;                        // the skinned primitive uses KHR_draco_mesh_compression
  size_t draco_bytes = 0;                    // its Draco stream(s)
  size_t draco_connectivity_bytes = 0;       // of which triangle connectivity
  std::string draco_method;                  // "edgebreaker" or "sequential"
  std::string draco_version;                 // Draco bitstream version, e.g. "2.2"
  int primitive_count = 0;                   // primitives merged into the model's mesh
  std::vector<GlbAttributeInfo> attributes;  // the skinned primitive's attributes, then "indices"
};

// Reads a .glb skinned hand: handrig's own files and any glTF 2.0 binary (Draco or plain
// buffers) whose skin's joints are the 25 WebXR joints by name, in either layout. Joints come
// back in WebXR order (JOINTS_0 remapped), with parents = the nearest joint ancestor in the
// file and local transforms relative to it (parent -1: relative to the scene, i.e. hand
// space); layout = WebXR when no joint has a joint parent. name = the scene's name, else its
// first node's, else the mesh's. extras_json = the scene's extras,
// else the asset's, else "{}". Weights are returned as decoded (not renormalised) and must sum
// to 1 within kReadWeightSumTolerance.
// Throws ModelError for: not a glb, truncated/corrupt container, invalid JSON, corrupt Draco
// stream, sizes or counts that disagree with the data, indices out of range, no skinned mesh,
// skins referencing missing nodes, missing/duplicate/unknown joint names, non-normalised
// weights, NaNs/infinities, a mesh larger than kMaxModelExtent; and, so that work and memory
// follow the file's size rather than what it claims or repeats: more than 4096 nodes or 64
// primitives, distinct buffer views that together claim more than the BIN chunk, primitives
// repeating the same data more than 8 times over (a primitive listed again is decoded once);
// and values no hand has: a node translation
// beyond 10 m, a scale outside 1e-3..1e3, a joint more than 10 m from its parent. The message
// names the JSON path (e.g. "nodes[3].translation[0] = 1e+20: beyond 10 m").
HandModel ReadHandModelGlb(const std::string& path, GlbFileInfo* info = nullptr);

// ReadHandModelGlb on bytes in memory; `source` names them in error messages.
HandModel DecodeHandModelGlb(std::span<const uint8_t> bytes, const std::string& source = "<memory>",
                             GlbFileInfo* info = nullptr);

// Largest |sum of a vertex's weights - 1| the reader accepts: files of other tools that use
// Draco's default 8-bit weights stay within it, weights that were never normalised do not.
inline constexpr double kReadWeightSumTolerance = 1e-2;

}  // namespace handrig::io
