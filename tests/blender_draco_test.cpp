// tools/blender_draco (libextern_draco.so, the decoder Blender's glTF add-on loads): loaded by
// path with dlopen and called by name as the add-on's ctypes does, on a Draco stream our test
// encodes (a 20 x 20 grid with a JOINTS-like uint8 attribute) and on corrupt streams, which must
// fail rather than crash; its encoder (Blender's export) round trip through its decoder.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

namespace {

// The add-on's functions, resolved by name from the built library.
struct Lib {
  void* handle = nullptr;
  void* (*create)() = nullptr;
  void (*release)(void*) = nullptr;
  bool (*decode)(void*, const void*, size_t) = nullptr;
  uint32_t (*vertex_count)(void*) = nullptr;
  uint32_t (*index_count)(void*) = nullptr;
  bool (*is_normalized)(void*, uint32_t) = nullptr;
  bool (*read_attribute)(void*, uint32_t, size_t, const char*) = nullptr;
  size_t (*attribute_bytes)(void*, uint32_t) = nullptr;
  void (*copy_attribute)(void*, uint32_t, void*) = nullptr;
  bool (*read_indices)(void*, size_t) = nullptr;
  size_t (*indices_bytes)(void*) = nullptr;
  void (*copy_indices)(void*, void*) = nullptr;
  void* (*encoder_create)(uint32_t) = nullptr;
  void (*encoder_release)(void*) = nullptr;
  void (*set_level)(void*, uint32_t) = nullptr;
  void (*set_bits)(void*, uint32_t, uint32_t, uint32_t, uint32_t, uint32_t) = nullptr;
  void (*set_indices)(void*, size_t, uint32_t, const void*) = nullptr;
  uint32_t (*set_attribute)(void*, const char*, size_t, const char*, const void*) = nullptr;
  bool (*encode)(void*, uint8_t) = nullptr;
  uint32_t (*encoded_vertices)(void*) = nullptr;
  uint32_t (*encoded_indices)(void*) = nullptr;
  uint64_t (*encoded_bytes)(void*) = nullptr;
  void (*encoder_copy)(void*, void*) = nullptr;
};

template <typename F>
void Resolve(void* handle, const char* name, F& f) {
  f = reinterpret_cast<F>(dlsym(handle, name));
  ASSERT_NE(f, nullptr) << name << " is not exported by " << HANDRIG_EXTERN_DRACO;
}

class ExternDraco : public ::testing::Test {
 protected:
  void SetUp() override {
    lib_.handle = dlopen(HANDRIG_EXTERN_DRACO, RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(lib_.handle, nullptr) << dlerror();
    Resolve(lib_.handle, "decoderCreate", lib_.create);
    Resolve(lib_.handle, "decoderRelease", lib_.release);
    Resolve(lib_.handle, "decoderDecode", lib_.decode);
    Resolve(lib_.handle, "decoderGetVertexCount", lib_.vertex_count);
    Resolve(lib_.handle, "decoderGetIndexCount", lib_.index_count);
    Resolve(lib_.handle, "decoderAttributeIsNormalized", lib_.is_normalized);
    Resolve(lib_.handle, "decoderReadAttribute", lib_.read_attribute);
    Resolve(lib_.handle, "decoderGetAttributeByteLength", lib_.attribute_bytes);
    Resolve(lib_.handle, "decoderCopyAttribute", lib_.copy_attribute);
    Resolve(lib_.handle, "decoderReadIndices", lib_.read_indices);
    Resolve(lib_.handle, "decoderGetIndicesByteLength", lib_.indices_bytes);
    Resolve(lib_.handle, "decoderCopyIndices", lib_.copy_indices);
    Resolve(lib_.handle, "encoderCreate", lib_.encoder_create);
    Resolve(lib_.handle, "encoderRelease", lib_.encoder_release);
    Resolve(lib_.handle, "encoderSetCompressionLevel", lib_.set_level);
    Resolve(lib_.handle, "encoderSetQuantizationBits", lib_.set_bits);
    Resolve(lib_.handle, "encoderSetIndices", lib_.set_indices);
    Resolve(lib_.handle, "encoderSetAttribute", lib_.set_attribute);
    Resolve(lib_.handle, "encoderEncode", lib_.encode);
    Resolve(lib_.handle, "encoderGetEncodedVertexCount", lib_.encoded_vertices);
    Resolve(lib_.handle, "encoderGetEncodedIndexCount", lib_.encoded_indices);
    Resolve(lib_.handle, "encoderGetByteLength", lib_.encoded_bytes);
    Resolve(lib_.handle, "encoderCopy", lib_.encoder_copy);
  }
  void TearDown() override {
    if (lib_.handle) dlclose(lib_.handle);
  }
  Lib lib_;
};

constexpr int kSide = 20;  // 400 points: indices do not fit UNSIGNED_BYTE
constexpr double kStep = 0.01;

struct Encoded {
  std::vector<char> stream;
  std::vector<float> positions;  // as encoded, 3 per point
  uint32_t position_id = 0, joints_id = 0;
};

Encoded EncodeGrid() {
  Encoded out;
  draco::Mesh mesh;
  mesh.set_num_points(kSide * kSide);
  std::vector<uint8_t> joints;
  for (int y = 0; y < kSide; ++y) {
    for (int x = 0; x < kSide; ++x) {
      out.positions.insert(out.positions.end(), {float(x * kStep), float(y * kStep), float(0.02 * std::sin(x + y))});
      joints.insert(joints.end(), {uint8_t(x), uint8_t(y), uint8_t(7), uint8_t(24)});
    }
  }
  auto add = [&](draco::GeometryAttribute::Type type, draco::DataType dt, int components, const void* values) {
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, components, dt, false, draco::DataTypeLength(dt) * components, 0);
    auto att = std::make_unique<draco::PointAttribute>(ga);
    att->SetIdentityMapping();
    att->Reset(mesh.num_points());
    att->buffer()->Write(0, values, draco::DataTypeLength(dt) * components * mesh.num_points());
    return mesh.AddAttribute(std::move(att));
  };
  const int p = add(draco::GeometryAttribute::POSITION, draco::DT_FLOAT32, 3, out.positions.data());
  const int j = add(draco::GeometryAttribute::GENERIC, draco::DT_UINT8, 4, joints.data());
  out.position_id = mesh.attribute(p)->unique_id();
  out.joints_id = mesh.attribute(j)->unique_id();
  for (int y = 0; y + 1 < kSide; ++y) {
    for (int x = 0; x + 1 < kSide; ++x) {
      const uint32_t a = y * kSide + x, b = a + 1, c = a + kSide, d = c + 1;
      mesh.AddFace({draco::PointIndex(a), draco::PointIndex(b), draco::PointIndex(d)});
      mesh.AddFace({draco::PointIndex(a), draco::PointIndex(d), draco::PointIndex(c)});
    }
  }
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
  draco::EncoderBuffer buffer;
  EXPECT_TRUE(encoder.EncodeMeshToBuffer(mesh, &buffer).ok());
  out.stream.assign(buffer.data(), buffer.data() + buffer.size());
  return out;
}

TEST_F(ExternDraco, DecodesAMeshAsTheAddOnReadsIt) {
  const Encoded e = EncodeGrid();
  void* d = lib_.create();
  ASSERT_NE(d, nullptr);
  ASSERT_TRUE(lib_.decode(d, e.stream.data(), e.stream.size()));
  const uint32_t n = lib_.vertex_count(d);
  ASSERT_EQ(n, uint32_t(kSide * kSide));
  EXPECT_EQ(lib_.index_count(d), uint32_t(6 * (kSide - 1) * (kSide - 1)));
  EXPECT_FALSE(lib_.is_normalized(d, e.joints_id));

  // POSITION as FLOAT VEC3: each decoded point on an encoded one within the 14-bit bound
  // (Edgebreaker may reorder points, so matched by nearest).
  ASSERT_TRUE(lib_.read_attribute(d, e.position_id, 5126, "VEC3"));
  ASSERT_EQ(lib_.attribute_bytes(d, e.position_id), size_t(n) * 3 * sizeof(float));
  std::vector<float> pos(3 * n);
  lib_.copy_attribute(d, e.position_id, pos.data());
  const double bound = 0.5 * std::sqrt(3.0) * ((kSide - 1) * kStep) / ((1 << 14) - 1) + 1e-7;
  double worst = 0;
  for (uint32_t i = 0; i < n; ++i) {
    double best = 1e9;
    for (uint32_t k = 0; k < n; ++k) {
      const double dx = pos[3 * i] - e.positions[3 * k], dy = pos[3 * i + 1] - e.positions[3 * k + 1],
                   dz = pos[3 * i + 2] - e.positions[3 * k + 2];
      best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, bound);

  // The uint8 attribute as UNSIGNED_BYTE VEC4 (JOINTS_0): exact, and tied to its point's position.
  ASSERT_TRUE(lib_.read_attribute(d, e.joints_id, 5121, "VEC4"));
  ASSERT_EQ(lib_.attribute_bytes(d, e.joints_id), size_t(n) * 4);
  std::vector<uint8_t> joints(4 * n);
  lib_.copy_attribute(d, e.joints_id, joints.data());
  for (uint32_t i = 0; i < n; ++i) {
    EXPECT_EQ(joints[4 * i], uint8_t(std::lround(pos[3 * i] / kStep))) << i;
    EXPECT_EQ(joints[4 * i + 1], uint8_t(std::lround(pos[3 * i + 1] / kStep))) << i;
    EXPECT_EQ(joints[4 * i + 3], 24) << i;
  }

  // Indices: 400 points do not fit UNSIGNED_BYTE; UNSIGNED_SHORT holds them all, in range.
  EXPECT_FALSE(lib_.read_indices(d, 5121));
  EXPECT_EQ(lib_.indices_bytes(d), 0u);
  ASSERT_TRUE(lib_.read_indices(d, 5123));
  ASSERT_EQ(lib_.indices_bytes(d), size_t(lib_.index_count(d)) * 2);
  std::vector<uint16_t> indices(lib_.index_count(d));
  lib_.copy_indices(d, indices.data());
  for (uint16_t i : indices) ASSERT_LT(i, n);

  // What the add-on cannot ask for fails: an unknown id, a component type or an accessor type.
  EXPECT_FALSE(lib_.read_attribute(d, 99, 5126, "VEC3"));
  EXPECT_EQ(lib_.attribute_bytes(d, 99), 0u);
  EXPECT_FALSE(lib_.read_attribute(d, e.position_id, 5124, "VEC3"));
  EXPECT_FALSE(lib_.read_attribute(d, e.position_id, 5126, "VEC7"));
  EXPECT_FALSE(lib_.read_indices(d, 5126));
  lib_.release(d);
}

TEST_F(ExternDraco, CorruptStreamsFailWithoutCrashing) {
  const Encoded e = EncodeGrid();
  void* d = lib_.create();
  ASSERT_NE(d, nullptr);
  // Nothing decoded yet: every read fails, counts are zero.
  EXPECT_EQ(lib_.vertex_count(d), 0u);
  EXPECT_FALSE(lib_.read_attribute(d, e.position_id, 5126, "VEC3"));
  EXPECT_FALSE(lib_.read_indices(d, 5125));
  EXPECT_FALSE(lib_.decode(d, nullptr, 0));
  EXPECT_FALSE(lib_.decode(d, e.stream.data(), 0));
  const std::string garbage = "glTF is not a Draco stream at all";
  EXPECT_FALSE(lib_.decode(d, garbage.data(), garbage.size()));
  EXPECT_EQ(lib_.vertex_count(d), 0u);
  // Every truncation of the stream fails.
  for (size_t n = 1; n < e.stream.size(); n += 7) {
    EXPECT_FALSE(lib_.decode(d, e.stream.data(), n)) << "truncated to " << n << " of " << e.stream.size() << " bytes";
  }
  // Flipped bytes: Draco may or may not notice, but a call never crashes and what decodes is consistent.
  int refused = 0;
  for (size_t at = 0; at < e.stream.size(); at += 3) {
    std::vector<char> bad = e.stream;
    bad[at] = char(~bad[at]);
    if (!lib_.decode(d, bad.data(), bad.size())) {
      ++refused;
      EXPECT_EQ(lib_.vertex_count(d), 0u);
      continue;
    }
    if (lib_.read_indices(d, 5125)) {
      std::vector<uint32_t> indices(lib_.indices_bytes(d) / 4);
      lib_.copy_indices(d, indices.data());
      for (uint32_t i : indices) ASSERT_LT(i, lib_.vertex_count(d));
    }
    if (lib_.read_attribute(d, e.position_id, 5126, "VEC3")) {
      EXPECT_EQ(lib_.attribute_bytes(d, e.position_id), size_t(lib_.vertex_count(d)) * 12);
    }
  }
  EXPECT_GT(refused, 0);
  // The header's magic altered: refused.
  std::vector<char> bad = e.stream;
  bad[0] = 'X';
  EXPECT_FALSE(lib_.decode(d, bad.data(), bad.size()));
  // A null decoder is refused by every call.
  EXPECT_FALSE(lib_.decode(nullptr, e.stream.data(), e.stream.size()));
  EXPECT_EQ(lib_.vertex_count(nullptr), 0u);
  EXPECT_EQ(lib_.index_count(nullptr), 0u);
  EXPECT_FALSE(lib_.read_indices(nullptr, 5125));
  lib_.copy_indices(nullptr, nullptr);
  lib_.release(nullptr);
  // The decoder still decodes a good stream after all that.
  ASSERT_TRUE(lib_.decode(d, e.stream.data(), e.stream.size()));
  EXPECT_EQ(lib_.vertex_count(d), uint32_t(kSide * kSide));
  lib_.release(d);
}

// The export path as the add-on drives it: attributes from glTF accessors, indices, levels and
// bits, encode, copy; the stream decodes (through our decoder) to the same grid.
TEST_F(ExternDraco, EncodesWhatItDecodes) {
  const Encoded grid = EncodeGrid();  // for its positions
  const uint32_t n = kSide * kSide;
  std::vector<uint8_t> joints;
  std::vector<uint16_t> indices;
  for (uint32_t i = 0; i < n; ++i) joints.insert(joints.end(), {uint8_t(i % kSide), uint8_t(i / kSide), 3, 24});
  for (int y = 0; y + 1 < kSide; ++y) {
    for (int x = 0; x + 1 < kSide; ++x) {
      const uint16_t a = y * kSide + x, b = a + 1, c = a + kSide, d = c + 1;
      indices.insert(indices.end(), {a, b, d, a, d, c});
    }
  }
  for (uint8_t preserve : {uint8_t(0), uint8_t(1)}) {
    void* e = lib_.encoder_create(n);
    ASSERT_NE(e, nullptr);
    const uint32_t position_id = lib_.set_attribute(e, "POSITION", 5126, "VEC3", grid.positions.data());
    const uint32_t joints_id = lib_.set_attribute(e, "JOINTS_0", 5121, "VEC4", joints.data());
    ASSERT_NE(position_id, ~0u);
    ASSERT_NE(joints_id, ~0u);
    EXPECT_NE(position_id, joints_id);
    lib_.set_indices(e, 5123, uint32_t(indices.size()), indices.data());
    lib_.set_level(e, 7);
    lib_.set_bits(e, 14, 10, 12, 10, 12);
    ASSERT_TRUE(lib_.encode(e, preserve)) << "preserve_triangle_order " << int(preserve);
    EXPECT_EQ(lib_.encoded_vertices(e), n);
    EXPECT_EQ(lib_.encoded_indices(e), indices.size());
    std::vector<char> stream(lib_.encoded_bytes(e));
    ASSERT_GT(stream.size(), 0u);
    EXPECT_LT(stream.size(), n * 16u);  // smaller than its float positions and u8 joints
    lib_.encoder_copy(e, stream.data());
    lib_.encoder_release(e);

    void* d = lib_.create();
    ASSERT_TRUE(lib_.decode(d, stream.data(), stream.size()));
    ASSERT_EQ(lib_.vertex_count(d), n);
    EXPECT_EQ(lib_.index_count(d), indices.size());
    ASSERT_TRUE(lib_.read_attribute(d, position_id, 5126, "VEC3"));
    ASSERT_TRUE(lib_.read_attribute(d, joints_id, 5121, "VEC4"));
    std::vector<float> pos(3 * n);
    std::vector<uint8_t> j(4 * n);
    lib_.copy_attribute(d, position_id, pos.data());
    lib_.copy_attribute(d, joints_id, j.data());
    // The joints are exact and say where their point was: the position within the 14-bit bound.
    const double bound = 0.5 * std::sqrt(3.0) * ((kSide - 1) * kStep) / ((1 << 14) - 1) + 1e-7;
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t k = j[4 * i] + kSide * j[4 * i + 1];
      ASSERT_LT(k, n);
      EXPECT_EQ(j[4 * i + 3], 24);
      const double dx = pos[3 * i] - grid.positions[3 * k], dy = pos[3 * i + 1] - grid.positions[3 * k + 1],
                   dz = pos[3 * i + 2] - grid.positions[3 * k + 2];
      EXPECT_LT(std::sqrt(dx * dx + dy * dy + dz * dz), bound) << i;
    }
    lib_.release(d);
  }
}

// What the exporter could hand it wrong: refused by a false encode, never a crash.
TEST_F(ExternDraco, EncoderRefusesInconsistentInput) {
  const Encoded grid = EncodeGrid();
  const uint32_t n = kSide * kSide;
  const std::vector<uint32_t> out_of_range = {0, 1, n};
  void* e = lib_.encoder_create(n);
  ASSERT_NE(lib_.set_attribute(e, "POSITION", 5126, "VEC3", grid.positions.data()), ~0u);
  lib_.set_indices(e, 5125, 3, out_of_range.data());
  EXPECT_FALSE(lib_.encode(e, 0));
  EXPECT_EQ(lib_.encoded_bytes(e), 0u);
  lib_.encoder_release(e);

  const std::vector<uint32_t> good = {0, 1, kSide};
  e = lib_.encoder_create(n);  // no POSITION
  lib_.set_indices(e, 5125, 3, good.data());
  EXPECT_FALSE(lib_.encode(e, 0));
  lib_.encoder_release(e);

  e = lib_.encoder_create(n);
  ASSERT_NE(lib_.set_attribute(e, "POSITION", 5126, "VEC3", grid.positions.data()), ~0u);
  EXPECT_EQ(lib_.set_attribute(e, "NORMAL", 5124, "VEC3", grid.positions.data()), ~0u);  // no such component type
  EXPECT_EQ(lib_.set_attribute(e, "NORMAL", 5126, "VEC9", grid.positions.data()), ~0u);
  EXPECT_EQ(lib_.set_attribute(e, "NORMAL", 5126, "VEC3", nullptr), ~0u);
  lib_.set_indices(e, 5125, 3, good.data());
  EXPECT_FALSE(lib_.encode(e, 0));  // an attribute was refused
  lib_.encoder_release(e);

  e = lib_.encoder_create(n);
  ASSERT_NE(lib_.set_attribute(e, "POSITION", 5126, "VEC3", grid.positions.data()), ~0u);
  lib_.set_indices(e, 5125, 2, good.data());  // not whole triangles
  EXPECT_FALSE(lib_.encode(e, 0));
  lib_.encoder_release(e);

  EXPECT_FALSE(lib_.encode(nullptr, 0));
  EXPECT_EQ(lib_.encoded_bytes(nullptr), 0u);
  EXPECT_EQ(lib_.set_attribute(nullptr, "POSITION", 5126, "VEC3", grid.positions.data()), ~0u);
  lib_.encoder_copy(nullptr, nullptr);
  lib_.encoder_release(nullptr);
}

}  // namespace
