// PLY reader: header parse, then one pass over the elements in file order. Every count the
// header declares is checked against the bytes that follow before anything is allocated.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "io/mesh/internal/byte_order.h"
#include "io/mesh/internal/errors.h"
#include "io/mesh/internal/file_bytes.h"
#include "io/mesh/internal/text.h"
#include "io/mesh/mesh_io.h"
#include "io/mesh/validate_mesh.h"
#include "core/huge_pages.h"
#include "core/parallel_for.h"

namespace handrig::io {

namespace {

using internal::Fail;
using internal::Load;
using internal::NumberStatus;
using internal::Quote;

constexpr size_t kNone = std::numeric_limits<size_t>::max();

enum class PlyType : uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct PlyTypeName {
  std::string_view name;
  PlyType type;
};
constexpr PlyTypeName kPlyTypeNames[] = {
    {"char", PlyType::kInt8},     {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
    {"uint8", PlyType::kUint8},   {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
    {"ushort", PlyType::kUint16}, {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
    {"int32", PlyType::kInt32},   {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
    {"float", PlyType::kFloat32}, {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
    {"float64", PlyType::kFloat64},
};

size_t SizeOf(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8: return 1;
    case PlyType::kInt16:
    case PlyType::kUint16: return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 1;
}
bool IsInteger(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }
bool IsSigned(PlyType t) { return t == PlyType::kInt8 || t == PlyType::kInt16 || t == PlyType::kInt32; }

// An integer-typed value at p (the header guarantees integer types where this is used).
int64_t LoadInteger(const unsigned char* p, PlyType t, bool little) {
  switch (t) {
    case PlyType::kInt8: return Load<int8_t>(p, little);
    case PlyType::kUint8: return Load<uint8_t>(p, little);
    case PlyType::kInt16: return Load<int16_t>(p, little);
    case PlyType::kUint16: return Load<uint16_t>(p, little);
    case PlyType::kInt32: return Load<int32_t>(p, little);
    case PlyType::kUint32: return Load<uint32_t>(p, little);
    case PlyType::kFloat32:
    case PlyType::kFloat64: break;
  }
  return 0;
}

double LoadReal(const unsigned char* p, PlyType t, bool little) {
  switch (t) {
    case PlyType::kFloat32: return Load<float>(p, little);
    case PlyType::kFloat64: return Load<double>(p, little);
    default: return static_cast<double>(LoadInteger(p, t, little));
  }
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kUint8;        // scalar type, or a list's entry type
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // lists only
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  size_t line = 0;  // header line that declared it
  std::vector<PlyProperty> properties;
  bool HasLists() const {
    return std::any_of(properties.begin(), properties.end(), [](const PlyProperty& p) { return p.is_list; });
  }
};

enum class PlyEncodingRead { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct PlyHeader {
  PlyEncodingRead encoding = PlyEncodingRead::kAscii;
  std::vector<PlyElement> elements;
  size_t data_offset = 0;  // first byte after "end_header\n"
  size_t data_line = 0;    // line number of that byte (ascii messages)
};

std::vector<std::string_view> SplitBlanks(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && internal::IsBlank(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !internal::IsBlank(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

PlyHeader ParseHeader(std::string_view bytes, std::string_view name) {
  if (!(bytes.starts_with("ply\n") || bytes.starts_with("ply\r\n")))
    Fail(name, "not a PLY file: it does not start with the line 'ply'");
  PlyHeader header;
  bool have_format = false;
  std::unordered_set<std::string> property_names;  // of the current element
  size_t pos = 0;
  size_t line_number = 0;
  while (true) {
    const size_t newline = bytes.find('\n', pos);
    if (newline == std::string_view::npos)
      Fail(name, "the PLY header ends at line ", line_number + 1, " without 'end_header': truncated or not a PLY file");
    std::string_view line = bytes.substr(pos, newline - pos);
    if (line.ends_with('\r')) line.remove_suffix(1);
    ++line_number;
    pos = newline + 1;
    if (line_number == 1) continue;  // the magic
    const std::vector<std::string_view> t = SplitBlanks(line);
    if (t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    const auto where = [&] { return internal::Message("PLY header line ", line_number, ": "); };

    if (t[0] == "format") {
      if (have_format) Fail(name, where(), "a second 'format' line");
      if (t.size() != 3) Fail(name, where(), "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (t[1] == "ascii") header.encoding = PlyEncodingRead::kAscii;
      else if (t[1] == "binary_little_endian") header.encoding = PlyEncodingRead::kBinaryLittleEndian;
      else if (t[1] == "binary_big_endian") header.encoding = PlyEncodingRead::kBinaryBigEndian;
      else Fail(name, where(), "unknown format ", Quote(t[1]));
      if (t[2] != "1.0" && t[2] != "1") Fail(name, where(), "unsupported PLY version ", Quote(t[2]), " (only 1.0)");
      have_format = true;
    } else if (t[0] == "element") {
      if (!have_format) Fail(name, where(), "'element' before the 'format' line");
      if (t.size() != 3) Fail(name, where(), "expected 'element <name> <count>'");
      PlyElement element;
      element.name = std::string(t[1]);
      element.line = line_number;
      int64_t count = 0;
      const NumberStatus status = internal::ParseInt(t[2], &count);
      if (status != NumberStatus::kOk || count < 0)
        Fail(name, where(), "the count of element '", element.name, "' is ", Quote(t[2]), ", not a non-negative integer");
      element.count = static_cast<uint64_t>(count);
      for (const PlyElement& e : header.elements)
        if (e.name == element.name) Fail(name, where(), "a second element named '", element.name, "'");
      header.elements.push_back(std::move(element));
      property_names.clear();
    } else if (t[0] == "property") {
      if (header.elements.empty()) Fail(name, where(), "'property' before any 'element'");
      PlyElement& element = header.elements.back();
      PlyProperty property;
      auto parse_type = [&](std::string_view type_name) {
        for (const PlyTypeName& n : kPlyTypeNames)
          if (n.name == type_name) return n.type;
        Fail(name, where(), "unknown property type ", Quote(type_name));
      };
      if (t.size() >= 2 && t[1] == "list") {
        if (t.size() != 5) Fail(name, where(), "expected 'property list <count type> <entry type> <name>'");
        property.is_list = true;
        property.count_type = parse_type(t[2]);
        property.type = parse_type(t[3]);
        property.name = std::string(t[4]);
        if (!IsInteger(property.count_type))
          Fail(name, where(), "the length type of list '", property.name, "' is ", Quote(t[2]), ", not an integer type");
      } else {
        if (t.size() != 3) Fail(name, where(), "expected 'property <type> <name>'");
        property.type = parse_type(t[1]);
        property.name = std::string(t[2]);
      }
      element.properties.push_back(std::move(property));
      if (!property_names.insert(element.properties.back().name).second)
        Fail(name, where(), "element '", element.name, "' has two properties named '", element.properties.back().name, "'");
    } else if (t[0] == "end_header") {
      if (t.size() != 1) Fail(name, where(), "unexpected text after 'end_header'");
      break;
    } else {
      Fail(name, where(), "unknown header keyword ", Quote(t[0]));
    }
  }
  if (!have_format) Fail(name, "the PLY header has no 'format' line");
  header.data_offset = pos;
  header.data_line = line_number + 1;
  return header;
}

// Which element/properties hold the mesh.
struct PlyRoles {
  size_t vertex = kNone;
  size_t xyz[3] = {kNone, kNone, kNone};
  size_t face = kNone;
  size_t face_list = kNone;
};

PlyRoles FindRoles(const PlyHeader& header, std::string_view name) {
  PlyRoles roles;
  for (size_t i = 0; i < header.elements.size(); ++i) {
    if (header.elements[i].name == "vertex") roles.vertex = i;
    if (header.elements[i].name == "face") roles.face = i;
  }
  if (roles.vertex == kNone) Fail(name, "the PLY header has no 'vertex' element: there are no vertices");
  const PlyElement& vertex = header.elements[roles.vertex];
  for (size_t c = 0; c < 3; ++c) {
    const std::string_view axis = std::string_view("xyz").substr(c, 1);
    for (size_t p = 0; p < vertex.properties.size(); ++p)
      if (vertex.properties[p].name == axis) roles.xyz[c] = p;
    if (roles.xyz[c] == kNone)
      Fail(name, "PLY header line ", vertex.line, ": the vertex element has no '", axis, "' property");
    if (vertex.properties[roles.xyz[c]].is_list)
      Fail(name, "PLY header line ", vertex.line, ": vertex property '", axis, "' is a list, not a number");
  }
  if (vertex.count == 0) Fail(name, "the mesh is empty: 'element vertex 0'");
  if (vertex.count > std::numeric_limits<uint32_t>::max())
    Fail(name, "PLY header line ", vertex.line, ": ", vertex.count, " vertices are more than 32-bit indices can address");
  if (roles.face != kNone) {
    const PlyElement& face = header.elements[roles.face];
    for (size_t p = 0; p < face.properties.size() && roles.face_list == kNone; ++p)
      if (face.properties[p].name == "vertex_indices" || face.properties[p].name == "vertex_index") roles.face_list = p;
    if (roles.face_list == kNone)
      Fail(name, "PLY header line ", face.line, ": the face element has no 'vertex_indices' (or 'vertex_index') list");
    const PlyProperty& list = face.properties[roles.face_list];
    if (!list.is_list) Fail(name, "PLY header line ", face.line, ": face property '", list.name, "' is not a list");
    if (!IsInteger(list.type))
      Fail(name, "PLY header line ", face.line, ": face property '", list.name, "' has non-integer vertex indices");
  }
  return roles;
}

class PlyReader {
 public:
  PlyReader(std::string_view bytes, std::string_view name)
      : bytes_(bytes),
        data_(reinterpret_cast<const unsigned char*>(bytes.data())),
        name_(name),
        header_(ParseHeader(bytes, name)),
        roles_(FindRoles(header_, name)),
        vertex_count_(header_.elements[roles_.vertex].count),
        little_(header_.encoding == PlyEncodingRead::kBinaryLittleEndian) {}

  Mesh Read(MeshReadReport* report) {
    if (header_.encoding == PlyEncodingRead::kAscii) ReadAscii();
    else ReadBinary();
    ValidateMesh(mesh_, name_);
    if (report) {
      *report = stats_;
      report->format = header_.encoding == PlyEncodingRead::kAscii             ? "ply ascii"
                       : header_.encoding == PlyEncodingRead::kBinaryBigEndian ? "ply binary_big_endian"
                                                                               : "ply binary_little_endian";
      report->file_vertex_count = vertex_count_;
      report->file_face_count = roles_.face == kNone ? 0 : header_.elements[roles_.face].count;
    }
    return std::move(mesh_);
  }

 private:
  // ---- shared by both encodings ----

  // One polygon's corners (already range-checked) as fan triangles; degenerate ones dropped.
  void EmitPolygon(const uint32_t* corners, size_t n) {
    if (n > 3) ++stats_.polygons_triangulated;
    ReserveMore(mesh_.indices, 3 * (n - 2));
    for (size_t k = 1; k + 1 < n; ++k) {
      const uint32_t a = corners[0], b = corners[k], c = corners[k + 1];
      if (a == b || b == c || a == c) {
        ++stats_.degenerate_triangles_dropped;
        continue;
      }
      mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
    }
  }

  // Where a value is, for messages: "byte offset N" or "line N" (formatted only on failure).
  struct Where {
    const char* unit;
    size_t value;
  };
  static Where ByteOffset(size_t offset) { return {"byte offset ", offset}; }
  static Where Line(size_t line) { return {"line ", line}; }

  void CheckPolygonSize(int64_t n, uint64_t face, Where where) const {
    if (n < 3) Fail(name_, "face ", face, " has ", n, " corners; a face needs at least 3 (", where.unit, where.value, ")");
    if (static_cast<uint64_t>(n) > kMaxPolygonCorners)
      Fail(name_, "face ", face, " has ", n, " corners, more than the ", kMaxPolygonCorners,
           " a sane mesh polygon has (", where.unit, where.value, ")");
  }

  uint32_t CheckIndex(int64_t index, uint64_t face, Where where) const {
    if (index < 0)
      Fail(name_, "face ", face, " has a negative vertex index ", index, " (", where.unit, where.value, ")");
    if (static_cast<uint64_t>(index) >= vertex_count_)
      Fail(name_, "face ", face, " refers to vertex ", index, ", but the file has only ", vertex_count_, " vertices (",
           where.unit, where.value, ")");
    return static_cast<uint32_t>(index);
  }

  // ---- binary ----

  size_t MinBinaryItemSize(size_t element_index) const {
    const PlyElement& e = header_.elements[element_index];
    size_t size = 0;
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const PlyProperty& prop = e.properties[p];
      size += prop.is_list ? SizeOf(prop.count_type) : SizeOf(prop.type);
      if (element_index == roles_.face && p == roles_.face_list) size += 3 * SizeOf(prop.type);
    }
    return size;
  }

  [[noreturn]] void FailTruncated(const PlyElement& e, uint64_t item, size_t offset) const {
    Fail(name_, "truncated: item ", item, " of element '", e.name, "' runs past the end of the file (", bytes_.size(),
         " bytes) at byte offset ", offset);
  }

  // Walks one item starting at pos; records each property's start in starts (if given) and
  // returns the offset after the item. Lists are checked to fit in the file.
  size_t ScanBinaryItem(const PlyElement& e, uint64_t item, size_t pos, size_t* starts) const {
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const PlyProperty& prop = e.properties[p];
      if (starts) starts[p] = pos;
      if (!prop.is_list) {
        if (bytes_.size() - pos < SizeOf(prop.type)) FailTruncated(e, item, pos);
        pos += SizeOf(prop.type);
        continue;
      }
      if (bytes_.size() - pos < SizeOf(prop.count_type)) FailTruncated(e, item, pos);
      const int64_t n = LoadInteger(data_ + pos, prop.count_type, little_);
      if (n < 0)
        Fail(name_, "list '", prop.name, "' of item ", item, " of element '", e.name, "' has a negative length ", n,
             " (byte offset ", pos, ")");
      pos += SizeOf(prop.count_type);
      if (static_cast<uint64_t>(n) > (bytes_.size() - pos) / SizeOf(prop.type))
        Fail(name_, "list '", prop.name, "' of item ", item, " of element '", e.name, "' claims ", n,
             " entries, which run past the end of the file (byte offset ", pos - SizeOf(prop.count_type), ")");
      pos += static_cast<size_t>(n) * SizeOf(prop.type);
    }
    return pos;
  }

  void ReadBinary() {
    size_t pos = header_.data_offset;
    for (size_t i = 0; i < header_.elements.size(); ++i) {
      const PlyElement& e = header_.elements[i];
      const size_t min_size = MinBinaryItemSize(i);
      const size_t remaining = bytes_.size() - pos;
      if (min_size > 0 && e.count > remaining / min_size)
        Fail(name_, "PLY header line ", e.line, " declares ", e.count, " '", e.name, "' items of at least ", min_size,
             " bytes each, but only ", remaining, " bytes follow byte offset ", pos,
             ": the header lies or the file is truncated");
      if (i == roles_.vertex) pos = ReadBinaryVertices(e, pos);
      else if (i == roles_.face) pos = ReadBinaryFaces(e, pos);
      else if (!e.HasLists()) pos += static_cast<size_t>(e.count) * min_size;
      else
        for (uint64_t item = 0; item < e.count; ++item) pos = ScanBinaryItem(e, item, pos, nullptr);
    }
  }

  size_t ReadBinaryVertices(const PlyElement& e, size_t pos) {
    const size_t count = static_cast<size_t>(e.count);
    ResizeHuge(mesh_.positions, 3 * count);
    float* out = mesh_.positions.data();
    const PlyType types[3] = {e.properties[roles_.xyz[0]].type, e.properties[roles_.xyz[1]].type,
                              e.properties[roles_.xyz[2]].type};
    if (e.HasLists()) {  // rare: variable-size vertices, walked one by one
      std::vector<size_t> starts(e.properties.size());
      for (size_t v = 0; v < count; ++v) {
        pos = ScanBinaryItem(e, v, pos, starts.data());
        for (size_t c = 0; c < 3; ++c) out[3 * v + c] = ToFloat(LoadReal(data_ + starts[roles_.xyz[c]], types[c], little_), v, c, starts[roles_.xyz[c]]);
      }
      return pos;
    }
    size_t offsets[3] = {0, 0, 0};
    size_t stride = 0;
    for (size_t p = 0; p < e.properties.size(); ++p) {
      for (size_t c = 0; c < 3; ++c)
        if (p == roles_.xyz[c]) offsets[c] = stride;
      stride += SizeOf(e.properties[p].type);
    }
    const unsigned char* in = data_ + pos;
    const bool native_floats = little_ == internal::kHostIsLittleEndian && types[0] == PlyType::kFloat32 &&
                               types[1] == PlyType::kFloat32 && types[2] == PlyType::kFloat32;
    if (native_floats && stride == 12 && offsets[0] == 0 && offsets[1] == 4 && offsets[2] == 8) {
      std::memcpy(out, in, 12 * count);  // handrig's own layout: the file is the array
    } else if (native_floats) {
      ParallelFor(count, 0, [&](size_t begin, size_t end, size_t) {
        for (size_t v = begin; v < end; ++v)
          for (size_t c = 0; c < 3; ++c) std::memcpy(&out[3 * v + c], in + v * stride + offsets[c], 4);
      }, 1 << 16);
    } else {
      ParallelFor(count, 0, [&](size_t begin, size_t end, size_t) {
        for (size_t v = begin; v < end; ++v)
          for (size_t c = 0; c < 3; ++c) {
            const size_t at = v * stride + offsets[c];
            out[3 * v + c] = ToFloat(LoadReal(in + at, types[c], little_), v, c, pos + at);
          }
      }, 1 << 16);
    }
    return pos + count * stride;
  }

  // A coordinate stored wider than float: values beyond float's range are refused here;
  // NaN and infinities pass through to ValidateMesh, which names the vertex.
  float ToFloat(double value, size_t vertex, size_t axis, size_t offset) const {
    if (std::isfinite(value) && std::fabs(value) > FLT_MAX)
      Fail(name_, "vertex ", vertex, " has ", "xyz"[axis], " = ", value, ", beyond the range of a 32-bit float (byte offset ",
           offset, ")");
    return static_cast<float>(value);
  }

  size_t ReadBinaryFaces(const PlyElement& e, size_t pos) {
    if (size_t end = ReadBinaryTrianglesFast(e, pos); end != kNone) return end;
    const PlyProperty& list = e.properties[roles_.face_list];
    const size_t index_size = SizeOf(list.type);
    mesh_.indices.clear();
    ReserveHuge(mesh_.indices, 3 * static_cast<size_t>(e.count));  // bounded: a face takes >= 4 bytes
    std::vector<size_t> starts(e.properties.size());
    std::vector<uint32_t> corners;
    for (uint64_t f = 0; f < e.count; ++f) {
      pos = ScanBinaryItem(e, f, pos, starts.data());
      size_t at = starts[roles_.face_list];
      const int64_t n = LoadInteger(data_ + at, list.count_type, little_);
      CheckPolygonSize(n, f, ByteOffset(at));
      at += SizeOf(list.count_type);
      corners.resize(static_cast<size_t>(n));
      for (size_t k = 0; k < corners.size(); ++k, at += index_size)
        corners[k] = CheckIndex(LoadInteger(data_ + at, list.type, little_), f, ByteOffset(at));
      EmitPolygon(corners.data(), corners.size());
    }
    return pos;
  }

  // handrig's own layout and most writers': faces holding only a little-endian list of
  // 32-bit indices, all triangles. Converted in parallel, checking each count is 3 as it
  // goes; returns kNone (nothing kept) at the first face that does not fit, so the general
  // path reads the element again and reports precisely.
  size_t ReadBinaryTrianglesFast(const PlyElement& e, size_t pos) {
    const PlyProperty& list = e.properties[roles_.face_list];
    const size_t count_size = SizeOf(list.count_type);
    if (e.properties.size() != 1 || !little_ || !internal::kHostIsLittleEndian || SizeOf(list.type) != 4) return kNone;
    if (IsSigned(list.type) && vertex_count_ > static_cast<uint64_t>(std::numeric_limits<int32_t>::max())) return kNone;
    const size_t stride = count_size + 12;
    const size_t faces = static_cast<size_t>(e.count);
    if (faces > (bytes_.size() - pos) / stride) return kNone;
    const unsigned char* in = data_ + pos;
    const uint32_t vertex_count = static_cast<uint32_t>(vertex_count_);
    ResizeHuge(mesh_.indices, 3 * faces);
    uint32_t* out = mesh_.indices.data();

    struct ChunkResult {
      size_t begin = 0, kept = 0, dropped = 0;
      bool ok = true;
    };
    std::vector<ChunkResult> results(ResolveThreads(0));
    const size_t chunks = ParallelFor(faces, 0, [&](size_t begin, size_t end, size_t chunk) {
      ChunkResult r;
      r.begin = begin;
      uint32_t* w = out + 3 * begin;
      for (size_t f = begin; f < end; ++f) {
        const unsigned char* p = in + f * stride;
        uint32_t n = p[0];
        if (count_size == 2) n = Load<uint16_t>(p, true);
        else if (count_size == 4) n = Load<uint32_t>(p, true);
        uint32_t t[3];
        std::memcpy(t, p + count_size, 12);
        if (n != 3 || t[0] >= vertex_count || t[1] >= vertex_count || t[2] >= vertex_count) {
          r.ok = false;
          break;
        }
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
          ++r.dropped;
          continue;
        }
        std::memcpy(w, t, 12);
        w += 3;
      }
      r.kept = static_cast<size_t>(w - (out + 3 * begin)) / 3;
      results[chunk] = r;
    }, 1 << 16);
    size_t kept = 0, dropped = 0;
    for (size_t c = 0; c < chunks; ++c) {
      if (!results[c].ok) {
        mesh_.indices.clear();
        return kNone;
      }
      if (kept != results[c].begin)
        std::memmove(out + 3 * kept, out + 3 * results[c].begin, 12 * results[c].kept);
      kept += results[c].kept;
      dropped += results[c].dropped;
    }
    mesh_.indices.resize(3 * kept);
    stats_.degenerate_triangles_dropped += dropped;
    return pos + faces * stride;
  }

  // ---- ascii ----

  void ReadAscii() {
    internal::TextCursor cursor(bytes_.substr(header_.data_offset), header_.data_line);
    std::vector<uint32_t> corners;
    for (size_t i = 0; i < header_.elements.size(); ++i) {
      const PlyElement& e = header_.elements[i];
      if (e.properties.empty()) continue;
      // Every number takes at least one character and one separator.
      size_t min_numbers = e.properties.size();
      if (i == roles_.face) min_numbers += 3;
      const size_t remaining = static_cast<size_t>(cursor.end - cursor.p);
      if (e.count > (remaining + 1) / 2 / min_numbers)
        Fail(name_, "PLY header line ", e.line, " declares ", e.count, " '", e.name, "' items of at least ", min_numbers,
             " numbers each, but only ", remaining, " bytes of text follow line ", cursor.line,
             ": the header lies or the file is truncated");
      if (i == roles_.vertex) ResizeHuge(mesh_.positions, 3 * static_cast<size_t>(e.count));
      if (i == roles_.face) ReserveHuge(mesh_.indices, 3 * static_cast<size_t>(e.count));
      for (uint64_t item = 0; item < e.count; ++item) {
        for (size_t p = 0; p < e.properties.size(); ++p) {
          const PlyProperty& prop = e.properties[p];
          auto fail_missing = [&](const char* what) {
            Fail(name_, "truncated: the file ends (line ", cursor.line, ") in item ", item, " of element '", e.name,
                 "', where ", what, " of '", prop.name, "' should be");
          };
          if (!prop.is_list) {
            size_t axis = 3;
            if (i == roles_.vertex)
              for (size_t c = 0; c < 3; ++c)
                if (p == roles_.xyz[c]) axis = c;
            if (axis == 3) {  // a skipped value
              if (cursor.NextToken().empty()) fail_missing("the value");
              continue;
            }
            float value = 0;
            std::string_view token;
            const NumberStatus status = cursor.NextFloat(&value, &token);
            if (status == NumberStatus::kMissing) fail_missing("the value");
            mesh_.positions[3 * item + axis] = CheckCoordinate(status, value, token, item, axis, cursor.line);
            continue;
          }
          int64_t n = 0;
          std::string_view token;
          const NumberStatus length_status = cursor.NextInt(&n, &token);
          if (length_status == NumberStatus::kMissing) fail_missing("the length");
          if (length_status != NumberStatus::kOk || n < 0)
            Fail(name_, "line ", cursor.line, ": the length of list '", prop.name, "' in item ", item, " of element '",
                 e.name, "' is ", Quote(length_status == NumberStatus::kOk ? std::to_string(n) : std::string(token)),
                 ", not a non-negative integer");
          const bool is_face_list = i == roles_.face && p == roles_.face_list;
          if (!is_face_list) {
            for (int64_t k = 0; k < n; ++k)
              if (cursor.NextToken().empty()) fail_missing("an entry");
            continue;
          }
          CheckPolygonSize(n, item, Line(cursor.line));
          corners.resize(static_cast<size_t>(n));
          for (size_t k = 0; k < corners.size(); ++k) {
            int64_t index = 0;
            const NumberStatus status = cursor.NextInt(&index, &token);
            if (status == NumberStatus::kMissing) fail_missing("a vertex index");
            if (status != NumberStatus::kOk)
              Fail(name_, "line ", cursor.line, ": face ", item, " has the vertex index ", Quote(token),
                   ", not an integer");
            corners[k] = CheckIndex(index, item, Line(cursor.line));
          }
          EmitPolygon(corners.data(), corners.size());
        }
      }
    }
  }

  float CheckCoordinate(NumberStatus status, float value, std::string_view token, uint64_t vertex, size_t axis,
                        size_t line) const {
    if (status == NumberStatus::kOutOfRange)
      Fail(name_, "line ", line, ": vertex ", vertex, " has ", "xyz"[axis], " = ", Quote(token),
           ", beyond the range of a 32-bit float");
    if (status != NumberStatus::kOk)
      Fail(name_, "line ", line, ": vertex ", vertex, " has ", "xyz"[axis], " = ", Quote(token), ", not a number");
    if (!std::isfinite(value))
      Fail(name_, "line ", line, ": vertex ", vertex, " has a non-finite coordinate ", "xyz"[axis], " = ", value);
    return value;
  }

  std::string_view bytes_;
  const unsigned char* data_;
  std::string_view name_;
  PlyHeader header_;
  PlyRoles roles_;
  uint64_t vertex_count_;
  bool little_;
  Mesh mesh_;
  MeshReadReport stats_;
};

}  // namespace

Mesh ReadPlyFromMemory(std::string_view bytes, std::string_view name, MeshReadReport* report) {
  if (bytes.empty()) Fail(name, "the file is empty");
  return PlyReader(bytes, name).Read(report);
}

Mesh ReadPly(const std::string& path, MeshReadReport* report) {
  const internal::FileBytes file(path);
  return ReadPlyFromMemory(file.bytes(), path, report);
}

}  // namespace handrig::io
