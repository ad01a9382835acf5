// STL reader: binary or ascii facets, welded into an indexed mesh (first occurrence order).
#include <cmath>
#include <limits>
#include <string_view>

#include "io/mesh/internal/byte_order.h"
#include "io/mesh/internal/errors.h"
#include "io/mesh/internal/file_bytes.h"
#include "io/mesh/internal/stl_layout.h"
#include "io/mesh/internal/text.h"
#include "io/mesh/internal/weld.h"
#include "io/mesh/mesh_io.h"
#include "io/mesh/validate_mesh.h"
#include "core/huge_pages.h"

namespace handrig::io {

namespace {

using internal::Fail;
using internal::Quote;
using internal::WeldBits;

bool Equal(const float* a, const float* b) {
  return WeldBits(a[0]) == WeldBits(b[0]) && WeldBits(a[1]) == WeldBits(b[1]) && WeldBits(a[2]) == WeldBits(b[2]);
}

// Welds one facet's corners in, unless two of them are equal (then it is dropped before any
// of its corners become vertices, so no unused vertex appears).
void AddFacet(const float* corners, internal::PositionWelder& welder, Mesh& mesh, MeshReadReport& stats) {
  if (Equal(corners, corners + 3) || Equal(corners + 3, corners + 6) || Equal(corners, corners + 6)) {
    ++stats.degenerate_triangles_dropped;
    return;
  }
  for (int k = 0; k < 3; ++k) mesh.indices.push_back(welder.Add(corners + 3 * k));
}

void Finish(Mesh& mesh, MeshReadReport& stats, std::string_view name) {
  if (mesh.positions.empty()) {
    if (stats.file_face_count == 0) Fail(name, "the mesh is empty: the STL file has no facets");
    Fail(name, "the mesh is empty: all ", stats.file_face_count, " facets are degenerate (two equal corners)");
  }
  stats.file_vertex_count = 3 * stats.file_face_count;
  stats.welded_corners = mesh.indices.size() - mesh.vertex_count();
  ValidateMesh(mesh, name);
}

Mesh ReadBinaryStl(std::string_view bytes, std::string_view name, MeshReadReport& stats) {
  const size_t facets = internal::StlFacetCount(bytes);
  if (facets > std::numeric_limits<uint32_t>::max() / 3)
    Fail(name, "binary STL with ", facets, " facets: more corners than 32-bit indices can address");
  Mesh mesh;
  ReserveHuge(mesh.indices, 3 * facets);
  internal::PositionWelder welder(mesh.positions, 3 * facets);
  const unsigned char* data = reinterpret_cast<const unsigned char*>(bytes.data());
  for (size_t f = 0; f < facets; ++f) {
    const size_t at = internal::kStlHeaderSize + f * internal::kStlFacetSize + 12;  // after the normal
    float corners[9];
    for (size_t i = 0; i < 9; ++i) corners[i] = internal::Load<float>(data + at + 4 * i, true);
    for (size_t k = 0; k < 3; ++k) {
      const float* c = corners + 3 * k;
      if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
        Fail(name, "facet ", f, " corner ", k, " has a non-finite coordinate (", c[0], ", ", c[1], ", ", c[2],
             ") (byte offset ", at + 12 * k, ")");
    }
    AddFacet(corners, welder, mesh, stats);
  }
  stats.file_face_count = facets;
  stats.format = "stl binary";
  Finish(mesh, stats, name);
  return mesh;
}

Mesh ReadAsciiStl(std::string_view bytes, std::string_view name, MeshReadReport& stats) {
  internal::TextCursor cursor(bytes, 1);
  Mesh mesh;
  internal::PositionWelder welder(mesh.positions, bytes.size() / 64);
  auto skip_rest_of_line = [&] {
    while (cursor.p < cursor.end && *cursor.p != '\n') ++cursor.p;
  };
  auto expect = [&](std::string_view word, const char* where) {
    const std::string_view token = cursor.NextToken();
    if (token.empty()) Fail(name, "truncated: the file ends (line ", cursor.line, ") where '", word, "' ", where, " should be");
    if (token != word) Fail(name, "line ", cursor.line, ": expected '", word, "' ", where, ", found ", Quote(token));
  };
  expect("solid", "(ascii STL starts with it)");
  skip_rest_of_line();  // the solid's name
  size_t facets = 0;
  while (true) {
    const std::string_view token = cursor.NextToken();
    if (token.empty()) Fail(name, "truncated: the file ends (line ", cursor.line, ") without 'endsolid'");
    if (token == "endsolid") {
      skip_rest_of_line();
      const std::string_view next = cursor.NextToken();
      if (next.empty()) break;
      if (next != "solid") Fail(name, "line ", cursor.line, ": expected 'solid' or the end of the file after 'endsolid', found ", Quote(next));
      skip_rest_of_line();
      continue;
    }
    if (token != "facet") Fail(name, "line ", cursor.line, ": expected 'facet' or 'endsolid', found ", Quote(token));
    const size_t facet_line = cursor.line;
    expect("normal", "after 'facet'");
    for (int i = 0; i < 3; ++i)
      if (cursor.NextToken().empty()) Fail(name, "truncated: the file ends (line ", cursor.line, ") in the normal of facet ", facets);
    expect("outer", "(of 'outer loop')");
    expect("loop", "after 'outer'");
    float corners[9];
    for (size_t k = 0; k < 3; ++k) {
      expect("vertex", "(a facet has 3)");
      for (size_t axis = 0; axis < 3; ++axis) {
        float& value = corners[3 * k + axis];
        std::string_view number;
        const internal::NumberStatus status = cursor.NextFloat(&value, &number);
        if (status == internal::NumberStatus::kMissing)
          Fail(name, "truncated: the file ends (line ", cursor.line, ") in facet ", facets);
        if (status == internal::NumberStatus::kOutOfRange)
          Fail(name, "line ", cursor.line, ": facet ", facets, " corner ", k, " has ", "xyz"[axis], " = ", Quote(number),
               ", beyond the range of a 32-bit float");
        if (status != internal::NumberStatus::kOk)
          Fail(name, "line ", cursor.line, ": facet ", facets, " corner ", k, " has ", "xyz"[axis], " = ", Quote(number),
               ", not a number");
        if (!std::isfinite(value))
          Fail(name, "line ", cursor.line, ": facet ", facets, " corner ", k, " has a non-finite coordinate ",
               "xyz"[axis], " = ", value);
      }
    }
    expect("endloop", "after 3 vertices");
    expect("endfacet", "after 'endloop'");
    if (facets == std::numeric_limits<uint32_t>::max() / 3)
      Fail(name, "line ", facet_line, ": more facets than 32-bit indices can address");
    AddFacet(corners, welder, mesh, stats);
    ++facets;
  }
  stats.file_face_count = facets;
  stats.format = "stl ascii";
  Finish(mesh, stats, name);
  return mesh;
}

}  // namespace

Mesh ReadStlFromMemory(std::string_view bytes, std::string_view name, MeshReadReport* report) {
  if (bytes.empty()) Fail(name, "the file is empty");
  MeshReadReport stats;
  Mesh mesh;
  if (internal::HasBinaryStlSize(bytes)) {
    mesh = ReadBinaryStl(bytes, name, stats);
  } else if (internal::StartsWithSolid(bytes)) {
    mesh = ReadAsciiStl(bytes, name, stats);
  } else if (bytes.size() < internal::kStlHeaderSize) {
    Fail(name, "not an STL file: ", bytes.size(), " bytes are too few for binary STL (84-byte header) and it does not start with 'solid'");
  } else {
    const uint64_t facets = internal::StlFacetCount(bytes);
    Fail(name, "binary STL: the header says ", facets, " facets, which take ",
         internal::kStlHeaderSize + internal::kStlFacetSize * facets, " bytes, but the file has ", bytes.size(),
         " bytes (truncated, or not an STL file)");
  }
  if (report) *report = stats;
  return mesh;
}

Mesh ReadStl(const std::string& path, MeshReadReport* report) {
  const internal::FileBytes file(path);
  return ReadStlFromMemory(file.bytes(), path, report);
}

}  // namespace handrig::io
