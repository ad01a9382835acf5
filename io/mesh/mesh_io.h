// Reading and writing scan meshes: PLY (ascii, binary little/big endian), OBJ and STL (ascii,
// binary). Readers turn untrusted bytes into a validated io::Mesh or throw io::FormatError whose
// message names the source, what is wrong and where (line or byte offset). Writers replace the
// target file atomically (util::AtomicFile: temp file in the same folder, fsync, rename).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "core/mesh.h"

namespace handrig::io {

// What a reader saw while turning a file into a Mesh; pass nullptr where nobody asks.
struct MeshReadReport {
  std::string format;                       // e.g. "ply binary_little_endian", "obj", "stl ascii"
  size_t file_vertex_count = 0;             // vertices in the file (STL: facet corners)
  size_t file_face_count = 0;               // faces/polygons in the file (STL: facets)
  size_t polygons_triangulated = 0;         // faces with more than 3 corners, fan-triangulated
  size_t degenerate_triangles_dropped = 0;  // triangles with a repeated vertex, left out
  size_t welded_corners = 0;                // STL: corners merged into an earlier equal vertex
};

// A polygon with more corners than this is taken as a corrupt file, not a mesh.
inline constexpr size_t kMaxPolygonCorners = 1024;

// PLY: the "vertex" element's x, y, z (any scalar type; other properties skipped) and the
// "face" element's vertex_indices/vertex_index list (any count/index integer types), polygons
// fan-triangulated; other elements skipped. No face element reads as a point cloud.
Mesh ReadPly(const std::string& path, MeshReadReport* report = nullptr);
Mesh ReadPlyFromMemory(std::string_view bytes, std::string_view name, MeshReadReport* report = nullptr);

// OBJ: "v x y z ..." (extra values ignored) and "f" with v, v/vt, v//vn, v/vt/vn corners,
// negative (relative) indices, polygons fan-triangulated. Every other statement is ignored.
Mesh ReadObj(const std::string& path, MeshReadReport* report = nullptr);
Mesh ReadObjFromMemory(std::string_view bytes, std::string_view name, MeshReadReport* report = nullptr);

// STL, binary (chosen whenever the size matches the facet count, even if the header starts
// with "solid") or ascii. Corners with exactly equal positions (+0 == -0) become one vertex,
// numbered by first occurrence; facets with two equal corners are dropped.
Mesh ReadStl(const std::string& path, MeshReadReport* report = nullptr);
Mesh ReadStlFromMemory(std::string_view bytes, std::string_view name, MeshReadReport* report = nullptr);

enum class MeshFileFormat { kUnknown, kPly, kObj, kStl };

// The format by content ("ply" magic; binary STL size consistency; "solid" followed by
// "facet" or "endsolid"), then by the name's extension (.obj, .ply, .stl, any case).
MeshFileFormat DetectMeshFormat(std::string_view bytes, std::string_view name);

// Reads a mesh file of any supported format (see DetectMeshFormat); unknown formats throw.
Mesh LoadMesh(const std::string& path, MeshReadReport* report = nullptr);
Mesh LoadMeshFromMemory(std::string_view bytes, std::string_view name, MeshReadReport* report = nullptr);

// A file that could not be written: the message names the file and the system's reason.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class PlyEncoding { kBinaryLittleEndian, kBinaryBigEndian, kAscii };
enum class StlEncoding { kBinary, kAscii };

// Writers: validate the mesh (ValidateMesh: FormatError if invalid), then write it. WritePly's
// default is handrig's own layout, which ReadPly loads on its fast path: float x, y, z and
// "list uchar uint vertex_indices" triangles. Floats in text formats round-trip exactly.
// WritePly's `comment` (line breaks become spaces) is a second header comment after "written by
// handrig" (the generator's parameters, for example).
void WritePly(const std::string& path, const Mesh& mesh, PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian,
              std::string_view comment = {});
void WriteObj(const std::string& path, const Mesh& mesh);
void WriteStl(const std::string& path, const Mesh& mesh, StlEncoding encoding = StlEncoding::kBinary);
std::string WritePlyToMemory(const Mesh& mesh, PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);
std::string WriteObjToMemory(const Mesh& mesh);
std::string WriteStlToMemory(const Mesh& mesh, StlEncoding encoding = StlEncoding::kBinary);

}  // namespace handrig::io
