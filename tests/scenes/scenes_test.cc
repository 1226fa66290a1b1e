// Scenes: the committed glTF fixture, the shared real exports, bad input, EXT_meshopt_compression,
// builtin scenes (determinism, export round trip).
#include <gtest/gtest.h>

#include <meshoptimizer.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/srgb.h"
#include "scenes/builtin_scenes.h"
#include "scenes/gltf_loader.h"
#include "scenes/gltf_writer.h"
#include "tests/core/png_fixtures.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo::scenes {
namespace {

using testing::ErrorOf;

namespace fs = std::filesystem;
const fs::path kFixture = fs::path(CODEDVO_TEST_DIR) / "data/scenes/tiny.gltf";
const fs::path kShared = fs::path(CODEDVO_SHARED_DIR) / "scenes";
const fs::path kCornell = kShared / "cornell-box/cornellBox-2.80-Eevee-gltf.gltf";
const fs::path kGodot = kShared / "godot-living-room/living_room.glb";

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A glTF document whose one buffer is the file uri (bin_size bytes), cut into consecutive
// bufferViews of the given sizes.
nlohmann::json GltfWithViews(const std::string& uri, size_t bin_size,
                             const std::vector<size_t>& view_sizes) {
  nlohmann::json views = nlohmann::json::array();
  size_t offset = 0;
  for (size_t size : view_sizes) {
    views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
    offset += size;
  }
  return {{"asset", {{"version", "2.0"}}},
          {"buffers", {{{"uri", uri}, {"byteLength", bin_size}}}},
          {"bufferViews", views}};
}

// A float VEC3 POSITION accessor of count vertices in bufferView view, with its bounds.
nlohmann::json PositionAccessor(int view, int count, const std::vector<float>& max) {
  return {{"bufferView", view}, {"componentType", 5126}, {"count", count},
          {"type", "VEC3"},     {"min", {0, 0, 0}},      {"max", max}};
}

TEST(GltfLoader, TinyFixtureHierarchyMaterialsLightsAndWarnings) {
  const Scene s = LoadGltfScene(kFixture);
  ASSERT_EQ(s.triangles.size(), 3u);  // Quad (indexed) + triangle (non-indexed); line skipped.
  ASSERT_EQ(s.positions.size(), 7u);
  // Quad: root translation (0, 1, 0) then child scale 2: corner (0.5, 1, 0) -> (1, 3, 0).
  EXPECT_NEAR(s.positions[2].x, 1.0f, 1e-6);
  EXPECT_NEAR(s.positions[2].y, 3.0f, 1e-6);
  EXPECT_NEAR(s.normals[0].z, 1.0f, 1e-6);
  EXPECT_FLOAT_EQ(s.uvs[0].y, 1.0f);
  // Triangle: rotated 90 degrees about +Y, so (1, 0, 0) -> (0, 0, -1); normals computed (+X).
  EXPECT_NEAR(s.positions[5].x, 0.0f, 1e-6);
  EXPECT_NEAR(s.positions[5].z, -1.0f, 1e-6);
  EXPECT_NEAR(s.normals[4].x, 1.0f, 1e-6);
  // Materials: emission = factor * KHR_materials_emissive_strength.
  const Material& textured = s.materials[s.triangles[0].material];
  EXPECT_EQ(textured.name, "textured");
  EXPECT_FLOAT_EQ(textured.emission.x, 4.0f);
  EXPECT_FLOAT_EQ(textured.emission.y, 2.0f);
  EXPECT_FLOAT_EQ(textured.metallic, 0.0f);
  ASSERT_TRUE(textured.base_color_texture.Valid());
  EXPECT_FLOAT_EQ(textured.base_color_texture.scale.x, 2.0f);
  EXPECT_FLOAT_EQ(textured.base_color_texture.offset.x, 0.5f);
  const Material& plain = s.materials[s.triangles[2].material];
  EXPECT_FLOAT_EQ(plain.roughness, 0.3f);
  EXPECT_FLOAT_EQ(plain.base_color.y, 0.4f);
  // Texture: sRGB-decoded, nearest sampler; texel (1, 1) is grey 128 -> linear 0.2158.
  const Texture& tex = s.textures[textured.base_color_texture.texture];
  ASSERT_EQ(tex.width, 2);
  EXPECT_TRUE(tex.nearest);
  EXPECT_NEAR(tex.Sample({0.75f, 0.75f})[0], 0.21586f, 1e-4);
  EXPECT_NEAR(tex.Sample({0.25f, 0.25f})[0], 1.0f, 1e-6);  // Red texel.
  EXPECT_NEAR(tex.Sample({0.25f, 0.25f})[1], 0.0f, 1e-6);
  // KHR_texture_transform: uv' = offset + scale * uv.
  const Vec2f t = textured.base_color_texture.Transform({0.25f, 0.5f});
  EXPECT_FLOAT_EQ(t.x, 1.0f);
  EXPECT_FLOAT_EQ(t.y, 1.0f);
  // KHR_lights_punctual: point light at the lamp node.
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].type, Light::Type::kPoint);
  EXPECT_FLOAT_EQ(s.lights[0].position.y, 2.0f);
  EXPECT_FLOAT_EQ(s.lights[0].intensity.y, 5.0f);
  // One warning for the skipped line primitive.
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("line/point"), std::string::npos);
}

TEST(GltfLoader, ScaleConvertsUnits) {
  GltfLoadOptions options;
  options.scale = 0.001;
  const Scene s = LoadGltfScene(kFixture, options);
  EXPECT_NEAR(s.positions[2].y, 0.003f, 1e-9);
  EXPECT_NEAR(s.lights[0].position.y, 0.002f, 1e-9);
  options.scale = -1;
  // The library names the field, never the CLI flag.
  EXPECT_EQ(ErrorOf([&] { LoadGltfScene(kFixture, options); }),
            "glTF load options: scale must be positive and finite, got -1");
}

TEST(GltfLoader, SharedCornellBoxLoads) {
  const Scene s = LoadGltfScene(kCornell);
  EXPECT_EQ(s.triangles.size(), 4410u);
  EXPECT_EQ(s.materials.size(), 13u);
  EXPECT_EQ(s.textures.size(), 2u);
  bool light = false;
  for (const Material& m : s.materials)
    if (m.name == "light.000") light = MaxComponent(m.emission) > 0.9f;
  EXPECT_TRUE(light);
  Vec3f lo, hi;
  s.Bounds(&lo, &hi);
  EXPECT_NEAR(hi.x - lo.x, 4.0f, 1e-3);
  EXPECT_NEAR(hi.y - lo.y, 3.0f, 1e-3);
}

TEST(GltfLoader, SharedGodotLivingRoomLoads) {
  const Scene s = LoadGltfScene(kGodot);
  EXPECT_EQ(s.triangles.size(), 5088u);
  EXPECT_EQ(s.materials.size(), 7u);
  EXPECT_TRUE(s.textures.empty());
}

TEST(GltfLoader, MissingCorruptAndTruncatedFilesNameTheFile) {
  testing::TempDir dir;
  EXPECT_NE(ErrorOf([&] { LoadGltfScene(dir / "nope.gltf"); }).find("nope.gltf"),
            std::string::npos);
  WriteBytes(dir / "corrupt.gltf", "{ this is not json");
  const std::string corrupt = ErrorOf([&] { LoadGltfScene(dir / "corrupt.gltf"); });
  EXPECT_NE(corrupt.find("corrupt.gltf"), std::string::npos) << corrupt;
  const std::string glb = ReadTextFile(kGodot);
  WriteBytes(dir / "half.glb", glb.substr(0, glb.size() / 2));
  const std::string truncated = ErrorOf([&] { LoadGltfScene(dir / "half.glb"); });
  EXPECT_NE(truncated.find("half.glb"), std::string::npos) << truncated;
  EXPECT_NE(truncated.find("truncated"), std::string::npos) << truncated;
}

// tinygltf converts extras and extensions recursively: a 100,000-deep value is rejected before it
// parses, in .gltf and in a .glb's JSON chunk.
TEST(GltfLoader, DeeplyNestedJsonIsAnError) {
  testing::TempDir dir;
  const std::string deep =
      "{\"asset\": {\"version\": \"2.0\", \"extras\": " + std::string(100000, '[') +
      std::string(100000, ']') + "}}";
  WriteBytes(dir / "deep.gltf", deep);
  EXPECT_EQ(ErrorOf([&] { LoadGltfScene(dir / "deep.gltf"); }),
            (dir / "deep.gltf").string() + ": JSON nested deeper than 64 levels");
  std::string glb = "glTF";
  const auto u32 = [&glb](uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(static_cast<uint32_t>(20 + deep.size()));
  u32(static_cast<uint32_t>(deep.size()));
  glb += "JSON" + deep;
  WriteBytes(dir / "deep.glb", glb);
  EXPECT_EQ(ErrorOf([&] { LoadGltfScene(dir / "deep.glb"); }),
            (dir / "deep.glb").string() + ": JSON nested deeper than 64 levels");
}

TEST(GltfLoader, MissingTextureIsAnError) {
  testing::TempDir dir;
  fs::copy_file(kFixture, dir / "tiny.gltf");  // Without tiny.png beside it.
  const std::string e = ErrorOf([&] { LoadGltfScene(dir / "tiny.gltf"); });
  EXPECT_NE(e.find("tiny.gltf"), std::string::npos) << e;
  EXPECT_NE(e.find("tiny.png"), std::string::npos) << e;
}

// A texture PNG with valid CRCs but a corrupt zlib stream: one message naming the glTF and the
// image, and nothing from libpng on stderr.
TEST(GltfLoader, CorruptTexturePngIsOneMessageAndPrintsNothing) {
  testing::TempDir dir;
  fs::copy_file(kFixture, dir / "tiny.gltf");
  WriteBytes(dir / "tiny.png", testing::CorruptZlibPng(2, 2));
  std::string e;
  const std::string printed =
      testing::StderrDuring([&] { e = ErrorOf([&] { LoadGltfScene(dir / "tiny.gltf"); }); });
  EXPECT_EQ(printed, "");
  EXPECT_EQ(e, (dir / "tiny.gltf").string() +
                   ": glTF: image[0] 'tiny.png': corrupt or truncated image: IDAT: invalid "
                   "distance code");
}

// Texture alpha is kept as stored and colour is not premultiplied by it (PNG alpha is
// unassociated); the colour is sRGB-decoded.
TEST(GltfLoader, TextureAlphaIsNotPremultiplied) {
  testing::TempDir dir;
  fs::copy_file(kFixture, dir / "tiny.gltf");
  const std::string texel("\xc8\x64\x32\x80", 4);  // R, G, B, A = 200, 100, 50, 128.
  WriteBytes(
      dir / "tiny.png",
      testing::PngFile(testing::IhdrData(2, 2, 8, 6),
                       testing::StoredZlib(testing::Scanlines(texel + texel + texel + texel, 8))));
  const Scene s = LoadGltfScene(dir / "tiny.gltf");
  const Texture& tex =
      s.textures.at(s.materials[s.triangles[0].material].base_color_texture.texture);
  ASSERT_EQ(tex.texels.size(), 16u);
  for (int p = 0; p < 4; ++p) {
    EXPECT_FLOAT_EQ(tex.texels[4 * p + 0], SrgbToLinear(200 / 255.0f));
    EXPECT_FLOAT_EQ(tex.texels[4 * p + 1], SrgbToLinear(100 / 255.0f));
    EXPECT_FLOAT_EQ(tex.texels[4 * p + 2], SrgbToLinear(50 / 255.0f));
    EXPECT_FLOAT_EQ(tex.texels[4 * p + 3], 128 / 255.0f);
  }
}

TEST(GltfLoader, UnsupportedRequiredExtensionIsAnErrorOptionalAWarning) {
  testing::TempDir dir;
  fs::copy_file(fs::path(CODEDVO_TEST_DIR) / "data/scenes/tiny.png", dir / "tiny.png");
  nlohmann::json doc = nlohmann::json::parse(ReadTextFile(kFixture));
  doc["extensionsUsed"].push_back("KHR_materials_volume");
  WriteBytes(dir / "optional.gltf", doc.dump());
  const Scene s = LoadGltfScene(dir / "optional.gltf");
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_NE(s.warnings[0].find("KHR_materials_volume"), std::string::npos);
  doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  WriteBytes(dir / "required.gltf", doc.dump());
  const std::string e = ErrorOf([&] { LoadGltfScene(dir / "required.gltf"); });
  EXPECT_NE(e.find("required.gltf"), std::string::npos);
  EXPECT_NE(e.find("KHR_draco_mesh_compression"), std::string::npos);
}

// A .gltf whose vertex and index bufferViews are EXT_meshopt_compression streams, with an
// uncompressed fallback buffer that has no uri (as gltfpack writes them).
// A quad whose positions come from a dense accessor with two vertices replaced by sparse values
// (glTF 2.0 spec 3.6.2.3), and from a sparse accessor without a bufferView (zeros elsewhere).
// An index count that is not a multiple of 3 is a warning (glTF-Validator's
// MESH_PRIMITIVE_INCOMPATIBLE_MODE), not silently dropped; the whole triangles load.
TEST(GltfLoader, RaggedIndexCountIsAWarning) {
  testing::TempDir dir;
  const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 0};  // 5 used, padded to 12 bytes.
  std::string bin(reinterpret_cast<const char*>(positions.data()), 48);
  bin.append(reinterpret_cast<const char*>(indices.data()), 12);
  WriteBytes(dir / "r.bin", bin);
  nlohmann::json doc = GltfWithViews("r.bin", bin.size(), {48, 12});
  doc.update({{"accessors",
               {PositionAccessor(0, 4, {1, 1, 0}),
                {{"bufferView", 1}, {"componentType", 5123}, {"count", 5}, {"type", "SCALAR"}}}},
              {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
              {"nodes", {{{"mesh", 0}}}},
              {"scenes", {{{"nodes", {0}}}}},
              {"scene", 0}});
  WriteBytes(dir / "ragged.gltf", doc.dump());
  const Scene s = LoadGltfScene(dir / "ragged.gltf");
  EXPECT_EQ(s.triangles.size(), 1u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0], (dir / "ragged.gltf").string() +
                               ": 1 triangle primitive(s) have an index count that is not a "
                               "multiple of 3; the trailing indices are ignored");
}

TEST(GltfLoader, SparseAccessorsReplaceListedElements) {
  testing::TempDir dir;
  const std::vector<float> dense = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const std::vector<uint16_t> quad = {0, 1, 2, 0, 2, 3};
  const std::vector<uint8_t> sparse_index = {1, 3, 0, 0};  // Two indices, padded to 4 bytes.
  const std::vector<float> sparse_value = {2, 0, 0.5f, 0, 3, 0.25f};
  std::string bin;
  const auto append = [&](const void* data, size_t bytes) {
    bin.append(static_cast<const char*>(data), bytes);
  };
  append(dense.data(), 48);
  append(quad.data(), 12);
  append(sparse_index.data(), 4);
  append(sparse_value.data(), 24);
  WriteBytes(dir / "s.bin", bin);
  const auto sparse = [](int index_view, int value_view) {
    return nlohmann::json{{"count", 2},
                          {"indices", {{"bufferView", index_view}, {"componentType", 5121}}},
                          {"values", {{"bufferView", value_view}}}};
  };
  nlohmann::json with_view = PositionAccessor(0, 4, {2, 3, 0.5f}), zeros = with_view;
  with_view["sparse"] = zeros["sparse"] = sparse(2, 3);
  zeros.erase("bufferView");
  nlohmann::json doc = GltfWithViews("s.bin", bin.size(), {48, 12, 4, 24});
  doc.update({{"accessors",
               {with_view,
                {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}},
                zeros}},
              {"meshes",
               {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}},
                {{"primitives", {{{"attributes", {{"POSITION", 2}}}, {"indices", 1}}}}}}},
              {"nodes", {{{"mesh", 0}}, {{"mesh", 1}}}},
              {"scenes", {{{"nodes", {0, 1}}}}},
              {"scene", 0}});
  WriteBytes(dir / "sparse.gltf", doc.dump());
  const Scene s = LoadGltfScene(dir / "sparse.gltf");
  ASSERT_EQ(s.positions.size(), 8u);
  ASSERT_EQ(s.triangles.size(), 4u);
  const auto corner = [&](int mesh, int vertex) {
    return s.positions[s.triangles[2 * mesh].v[0] + vertex];
  };
  EXPECT_FLOAT_EQ(corner(0, 1).x, 2.0f);  // Replaced.
  EXPECT_FLOAT_EQ(corner(0, 1).z, 0.5f);
  EXPECT_FLOAT_EQ(corner(0, 2).x, 1.0f);   // Dense.
  EXPECT_FLOAT_EQ(corner(0, 3).y, 3.0f);   // Replaced.
  EXPECT_FLOAT_EQ(corner(1, 2).x, 0.0f);   // No bufferView: zero.
  EXPECT_FLOAT_EQ(corner(1, 3).z, 0.25f);  // Replaced.
  doc["accessors"][0]["sparse"]["count"] = 5;
  WriteBytes(dir / "bad.gltf", doc.dump());
  EXPECT_NE(ErrorOf([&] { LoadGltfScene(dir / "bad.gltf"); }).find("sparse count 5"),
            std::string::npos);
  doc["accessors"][0]["sparse"]["count"] = 2;
  doc["bufferViews"][2]["byteLength"] = 1;
  WriteBytes(dir / "bad.gltf", doc.dump());
  EXPECT_NE(ErrorOf([&] { LoadGltfScene(dir / "bad.gltf"); }).find("(sparse indices) reads past"),
            std::string::npos);
}

TEST(GltfLoader, AlphaModesAndTransmissionAreRead) {
  testing::TempDir dir;
  const std::vector<float> triangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  WriteBytes(dir / "t.bin", std::string(reinterpret_cast<const char*>(triangle.data()), 36));
  nlohmann::json doc = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"uri", "t.bin"}, {"byteLength", 36}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 3},
         {"type", "VEC3"},
         {"min", {0, 0, 0}},
         {"max", {1, 1, 0}}}}},
      {"extensionsUsed", {"KHR_materials_transmission"}},
      {"materials",
       {{{"name", "leaf"},
         {"alphaMode", "MASK"},
         {"alphaCutoff", 0.3},
         {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.7}}}}},
        {{"name", "glass"}, {"alphaMode", "BLEND"}},
        {{"name", "wall"}},
        {{"name", "pane"},
         {"extensions", {{"KHR_materials_transmission", {{"transmissionFactor", 0.8}}}}}}}},
      {"meshes",
       {{{"primitives",
          {{{"attributes", {{"POSITION", 0}}}, {"material", 0}},
           {{"attributes", {{"POSITION", 0}}}, {"material", 1}},
           {{"attributes", {{"POSITION", 0}}}, {"material", 2}},
           {{"attributes", {{"POSITION", 0}}}, {"material", 3}}}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  WriteBytes(dir / "alpha.gltf", doc.dump());
  const Scene s = LoadGltfScene(dir / "alpha.gltf");
  ASSERT_EQ(s.materials.size(), 4u);
  EXPECT_FLOAT_EQ(s.materials[3].transmission, 0.8f);
  EXPECT_TRUE(s.materials[3].IsCutout());
  EXPECT_EQ(s.materials[3].alpha_mode, AlphaMode::kOpaque);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.materials[0].alpha_mode, AlphaMode::kMask);
  EXPECT_FLOAT_EQ(s.materials[0].alpha_cutoff, 0.3f);
  EXPECT_FLOAT_EQ(s.materials[0].alpha, 0.7f);
  EXPECT_EQ(s.materials[1].alpha_mode, AlphaMode::kBlend);
  EXPECT_EQ(s.materials[2].alpha_mode, AlphaMode::kOpaque);
  EXPECT_FALSE(s.materials[2].IsCutout());
  doc["materials"][2]["alphaMode"] = "DITHER";
  WriteBytes(dir / "bad.gltf", doc.dump());
  EXPECT_NE(ErrorOf([&] {
              LoadGltfScene(dir / "bad.gltf");
            }).find("material 'wall': alphaMode 'DITHER' is not one of OPAQUE, MASK, BLEND"),
            std::string::npos);
}

// Tangents for normal maps: computed from the texture coordinates when TANGENT is absent (along
// +u, bitangent sign making w (n x t) follow -v), read and transformed when present (a mirroring
// node flips the sign).
TEST(GltfLoader, TangentsAreComputedOrReadAndTransformed) {
  testing::TempDir dir;
  // Quad in the z = 0 plane, normal +z; u along +y, v along +x (rotated texture).
  const std::vector<float> pos = {0, 0, 0, 0, 1, 0, 1, 1, 0, 1, 0, 0};
  const std::vector<float> uv = {0, 0, 1, 0, 1, 1, 0, 1};
  const std::vector<float> tangent = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
  const std::vector<uint16_t> idx = {0, 2, 1, 0, 3, 2};
  std::string bin;
  for (const auto* v : {&pos, &uv, &tangent})
    bin.append(reinterpret_cast<const char*>(v->data()), v->size() * 4);
  bin.append(reinterpret_cast<const char*>(idx.data()), 12);
  WriteBytes(dir / "q.bin", bin);
  nlohmann::json doc = GltfWithViews("q.bin", bin.size(), {48, 32, 64, 12});
  doc.update(
      {{"accessors",
        {PositionAccessor(0, 4, {1, 1, 0}),
         {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
         {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC4"}},
         {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
       {"meshes",
        {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}}, {"indices", 3}}}}},
         {{"primitives",
           {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}, {"TANGENT", 2}}},
             {"indices", 3}}}}}}},
       {"nodes", {{{"mesh", 0}}, {{"mesh", 1}, {"scale", {-1, 2, 1}}}}},
       {"scenes", {{{"nodes", {0, 1}}}}},
       {"scene", 0}});
  WriteBytes(dir / "quad.gltf", doc.dump());
  const Scene s = LoadGltfScene(dir / "quad.gltf");
  ASSERT_EQ(s.tangents.size(), 8u);
  ASSERT_EQ(s.tangent_signs.size(), 8u);
  for (int i = 0; i < 4; ++i) {
    // Computed: t = dP/du = +y; -dP/dv = -x = w (n x t) = w (z x y) = w (-x), so w = +1.
    EXPECT_NEAR(s.tangents[i].y, 1.0f, 1e-6f) << i;
    EXPECT_NEAR(std::fabs(s.tangents[i].x) + std::fabs(s.tangents[i].z), 0.0f, 1e-6f);
    EXPECT_EQ(s.tangent_signs[i], 1.0f);
    // Read: (1, 0, 0) through scale (-1, 2, 1) is -x, and the mirror flips w.
    EXPECT_NEAR(s.tangents[4 + i].x, -1.0f, 1e-6f);
    EXPECT_EQ(s.tangent_signs[4 + i], -1.0f);
  }
}

TEST(GltfLoader, MeshoptCompressedBuffersDecode) {
  testing::TempDir dir;
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.5f};
  const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
  std::vector<unsigned char> vbuf(meshopt_encodeVertexBufferBound(4, 12));
  vbuf.resize(meshopt_encodeVertexBuffer(vbuf.data(), vbuf.size(), pos.data(), 4, 12));
  std::vector<unsigned char> ibuf(meshopt_encodeIndexBufferBound(6, 4));
  ibuf.resize(meshopt_encodeIndexBuffer(ibuf.data(), ibuf.size(), idx.data(), 6));
  std::string compressed(vbuf.begin(), vbuf.end());
  while (compressed.size() % 4)
    compressed.push_back('\0');
  const size_t ioff = compressed.size();
  compressed.append(ibuf.begin(), ibuf.end());
  WriteBytes(dir / "c.bin", compressed);
  nlohmann::json doc = {
      {"asset", {{"version", "2.0"}}},
      {"extensionsUsed", {"EXT_meshopt_compression"}},
      {"extensionsRequired", {"EXT_meshopt_compression"}},
      {"buffers",
       {{{"uri", "c.bin"}, {"byteLength", compressed.size()}},
        {{"byteLength", 72}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}}},
      {"bufferViews",
       {{{"buffer", 1},
         {"byteOffset", 0},
         {"byteLength", 48},
         {"byteStride", 12},
         {"extensions",
          {{"EXT_meshopt_compression",
            {{"buffer", 0},
             {"byteOffset", 0},
             {"byteLength", vbuf.size()},
             {"byteStride", 12},
             {"count", 4},
             {"mode", "ATTRIBUTES"}}}}}},
        {{"buffer", 1},
         {"byteOffset", 48},
         {"byteLength", 24},
         {"extensions",
          {{"EXT_meshopt_compression",
            {{"buffer", 0},
             {"byteOffset", ioff},
             {"byteLength", ibuf.size()},
             {"byteStride", 4},
             {"count", 6},
             {"mode", "TRIANGLES"}}}}}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 4},
         {"type", "VEC3"},
         {"min", {0, 0, 0}},
         {"max", {1, 1, 0.5}}},
        {{"bufferView", 1}, {"componentType", 5125}, {"count", 6}, {"type", "SCALAR"}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  WriteBytes(dir / "meshopt.gltf", doc.dump());
  const Scene s = LoadGltfScene(dir / "meshopt.gltf");
  ASSERT_EQ(s.triangles.size(), 2u);
  ASSERT_EQ(s.positions.size(), 4u);
  EXPECT_FLOAT_EQ(s.positions[3].z, 0.5f);
  EXPECT_FLOAT_EQ(s.positions[2].x, 1.0f);
  std::set<uint32_t> used;
  for (const Triangle& t : s.triangles)
    used.insert(t.v.begin(), t.v.end());
  EXPECT_EQ(used.size(), 4u);
}

TEST(BuiltinScenes, DeterministicFromSeedAndRealSize) {
  for (const std::string& name : BuiltinSceneNames()) {
    const Scene a = MakeBuiltinScene(name, 7), b = MakeBuiltinScene(name, 7),
                c = MakeBuiltinScene(name, 8);
    ASSERT_EQ(a.positions.size(), b.positions.size()) << name;
    EXPECT_EQ(
        0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vec3f)));
    ASSERT_EQ(a.textures.size(), b.textures.size());
    EXPECT_EQ(a.textures[0].texels, b.textures[0].texels);
    EXPECT_NE(a.textures[0].texels, c.textures[0].texels) << name;
    EXPECT_TRUE(a.HasLights());
    Vec3f lo, hi;
    a.Bounds(&lo, &hi);
    EXPECT_NEAR(lo.y, 0.0f, 1e-6) << name;  // Floor at y = 0.
    EXPECT_GT(hi.y, 2.4f) << name;          // Real ceiling height.
    EXPECT_GT(std::max(hi.x - lo.x, hi.z - lo.z), 4.0f) << name;
  }
  EXPECT_NE(ErrorOf([] { MakeBuiltinScene("kitchen", 1); }).find("builtin:livingroom"),
            std::string::npos);
}

TEST(BuiltinScenes, ExportRoundTripsThroughTheLoader) {
  testing::TempDir dir;
  const Scene a = MakeBuiltinScene("livingroom", 3);
  WriteGlb(a, dir / "lr.glb");
  const Scene b = LoadGltfScene(dir / "lr.glb");
  EXPECT_EQ(b.triangles.size(), a.triangles.size());
  EXPECT_EQ(b.materials.size(), a.materials.size());
  EXPECT_EQ(b.textures.size(), a.textures.size());
  EXPECT_TRUE(b.warnings.empty());
  // Emission survives via KHR_materials_emissive_strength; textures to 8-bit sRGB precision.
  float max_emission = 0;
  for (const Material& m : b.materials)
    max_emission = std::max(max_emission, MaxComponent(m.emission));
  EXPECT_NEAR(max_emission, 9.0f, 1e-4);
  const Texture& ta = a.textures[0];
  const Texture& tb = b.textures[0];
  ASSERT_EQ(ta.texels.size(), tb.texels.size());
  double worst = 0;
  for (size_t i = 0; i < ta.texels.size(); ++i)
    worst = std::max(worst, std::fabs(double(ta.texels[i]) - tb.texels[i]));
  EXPECT_LT(worst, 0.01);
  Vec3f la, ha, lb, hb;
  a.Bounds(&la, &ha);
  b.Bounds(&lb, &hb);
  EXPECT_FLOAT_EQ(ha.x, hb.x);
  EXPECT_FLOAT_EQ(la.z, lb.z);
}

}  // namespace
}  // namespace codedvo::scenes
