// OBJ reader: one pass over the lines; only "v" and "f" matter.
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "io/mesh/internal/errors.h"
#include "io/mesh/internal/file_bytes.h"
#include "io/mesh/internal/text.h"
#include "io/mesh/mesh_io.h"
#include "io/mesh/validate_mesh.h"
#include "core/huge_pages.h"

namespace handrig::io {

namespace {

using internal::Fail;
using internal::NumberStatus;
using internal::Quote;

// One face corner ("7", "7/2", "7//3", "7/2/3", "-1/-1/-1") at the cursor: the vertex number,
// the rest only checked for being made of indices and slashes. False if it is not a corner;
// *token is the corner's text either way.
bool NextCorner(internal::TextCursor& cursor, int64_t* index, std::string_view* token) {
  const char* start = cursor.p;
  NumberStatus status;
  const char* q = internal::ScanInt(start, cursor.end, index, &status);
  *token = cursor.TokenFrom(start);
  cursor.p = start + token->size();
  if (status != NumberStatus::kOk) return false;
  if (q == cursor.p) return true;
  if (*q != '/') return false;
  for (; q < cursor.p; ++q)
    if (*q != '/' && *q != '-' && static_cast<unsigned char>(*q - '0') >= 10) return false;
  return true;
}

}  // namespace

Mesh ReadObjFromMemory(std::string_view bytes, std::string_view name, MeshReadReport* report) {
  if (bytes.empty()) Fail(name, "the file is empty");
  Mesh mesh;
  MeshReadReport stats;
  // Positive indices may point forward (vertices defined later); the largest is checked at
  // the end, against the final count, with the line where it appeared.
  uint64_t max_index = 0;
  size_t max_index_line = 0;
  std::vector<uint32_t> corners;
  const char* p = bytes.data();
  const char* const end = p + bytes.size();
  size_t line = 0;
  while (p < end) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!eol) eol = end;
    ++line;
    const char* start = p;
    p = eol < end ? eol + 1 : end;
    while (start < eol && internal::IsBlank(*start)) ++start;
    // Only "v" and "f" statements (the keyword alone, or followed by a blank) matter.
    if (start == eol || (start[0] != 'v' && start[0] != 'f') || (eol - start > 1 && !internal::IsBlank(start[1])))
      continue;
    internal::TextCursor cursor(std::string_view(start + 1, static_cast<size_t>(eol - start - 1)), line);

    if (start[0] == 'v') {
      ReserveMore(mesh.positions, 3);
      const size_t vertex = mesh.positions.size() / 3;
      for (size_t axis = 0; axis < 3; ++axis) {
        float value = 0;
        std::string_view token;
        const NumberStatus status = cursor.NextFloat(&value, &token);
        if (status == NumberStatus::kMissing) Fail(name, "line ", line, ": vertex ", vertex, " has fewer than 3 coordinates");
        if (status == NumberStatus::kNotANumber)
          Fail(name, "line ", line, ": vertex ", vertex, " has ", "xyz"[axis], " = ", Quote(token), ", not a number");
        if (status == NumberStatus::kOutOfRange)
          Fail(name, "line ", line, ": vertex ", vertex, " has ", "xyz"[axis], " = ", Quote(token),
               ", beyond the range of a 32-bit float");
        if (!std::isfinite(value))
          Fail(name, "line ", line, ": vertex ", vertex, " has a non-finite coordinate ", "xyz"[axis], " = ", value);
        mesh.positions.push_back(value);
      }
      continue;  // w, colours: ignored
    }

    const size_t face = stats.file_face_count++;
    const int64_t vertex_count = static_cast<int64_t>(mesh.positions.size() / 3);
    corners.clear();
    for (cursor.SkipSpace(); cursor.p < cursor.end; cursor.SkipSpace()) {
      if (corners.size() == kMaxPolygonCorners)
        Fail(name, "line ", line, ": face ", face, " has more than the ", kMaxPolygonCorners,
             " corners a sane mesh polygon has");
      int64_t index = 0;
      std::string_view token;
      if (!NextCorner(cursor, &index, &token))
        Fail(name, "line ", line, ": face ", face, " has the corner ", Quote(token), ", not a vertex index");
      if (index == 0) Fail(name, "line ", line, ": face ", face, " has vertex index 0; OBJ counts vertices from 1");
      if (index < 0) {
        if (-index > vertex_count)
          Fail(name, "line ", line, ": face ", face, " has the relative index ", index,
               ", which points before the first vertex (", vertex_count, " vertices so far)");
        index += vertex_count;
      } else {
        if (static_cast<uint64_t>(index) > std::numeric_limits<uint32_t>::max())
          Fail(name, "line ", line, ": face ", face, " refers to vertex ", index, ", beyond 32-bit indices");
        if (static_cast<uint64_t>(index) > max_index) {
          max_index = static_cast<uint64_t>(index);
          max_index_line = line;
        }
        index -= 1;
      }
      corners.push_back(static_cast<uint32_t>(index));
    }
    if (corners.size() < 3)
      Fail(name, "line ", line, ": face ", face, " has ", corners.size(), " corners; a face needs at least 3");
    if (corners.size() > 3) ++stats.polygons_triangulated;
    ReserveMore(mesh.indices, 3 * (corners.size() - 2));
    for (size_t k = 1; k + 1 < corners.size(); ++k) {
      const uint32_t a = corners[0], b = corners[k], c = corners[k + 1];
      if (a == b || b == c || a == c) {
        ++stats.degenerate_triangles_dropped;
        continue;
      }
      mesh.indices.insert(mesh.indices.end(), {a, b, c});
    }
  }

  const size_t vertex_count = mesh.positions.size() / 3;
  if (vertex_count == 0) Fail(name, "the mesh is empty: no 'v' lines (is this an OBJ file?)");
  if (max_index > vertex_count)
    Fail(name, "line ", max_index_line, ": a face refers to vertex ", max_index, ", but the file has only ",
         vertex_count, " vertices");
  ValidateMesh(mesh, name);
  if (report) {
    *report = stats;
    report->format = "obj";
    report->file_vertex_count = vertex_count;
  }
  return mesh;
}

Mesh ReadObj(const std::string& path, MeshReadReport* report) {
  const internal::FileBytes file(path);
  return ReadObjFromMemory(file.bytes(), path, report);
}

}  // namespace handrig::io
