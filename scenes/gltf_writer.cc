// Binary glTF 2.0 writer (Khronos glTF 2.0 spec, section 4.4 GLB file format): a 12-byte
// header, a JSON chunk and a BIN chunk, each padded to 4 bytes.
#include "scenes/gltf_writer.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/srgb.h"

namespace codedvo::scenes {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class BinWriter {
 public:
  // Appends bytes (4-byte aligned) as a new bufferView; returns its index.
  int AddView(const void* data, size_t size, json* views, int target = 0) {
    while (bin_.size() % 4)
      bin_.push_back('\0');
    json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", size}};
    if (target) view["target"] = target;
    bin_.append(static_cast<const char*>(data), size);
    views->push_back(view);
    return static_cast<int>(views->size()) - 1;
  }
  std::string& bytes() { return bin_; }

 private:
  std::string bin_;
};

// Encodes a texture as PNG bytes (through a temporary file: core/image_io writes files).
std::string EncodePng(const Texture& texture, bool srgb, const fs::path& target) {
  Image image(texture.width, texture.height, 4);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const float v = std::clamp(texture.texels[i], 0.0f, 1.0f);
    image.pixels[i] = (srgb && i % 4 != 3) ? LinearToSrgb(v) : v;
  }
  std::random_device entropy;
  const fs::path temp = target.parent_path() / (".texture-" + std::to_string(entropy()) + "-" +
                                                target.filename().string() + ".png");
  std::string bytes;
  std::error_code ec;
  try {
    WriteImage(temp, image);
    bytes = ReadTextFile(temp);
  } catch (const Error& e) {
    fs::remove(temp, ec);
    // Name the output, not the internal temporary file.
    std::string reason = e.what();
    const std::string prefix = temp.string() + ": ";
    if (reason.compare(0, prefix.size(), prefix) == 0) reason.erase(0, prefix.size());
    ThrowFileError(target, "cannot encode texture '" + texture.name + "': " + reason);
  }
  fs::remove(temp, ec);
  return bytes;
}

json TextureInfoJson(const TextureRef& ref, int gltf_texture, std::set<std::string>* used) {
  json info = {{"index", gltf_texture}};
  if (ref.offset.x != 0 || ref.offset.y != 0 || ref.scale.x != 1 || ref.scale.y != 1 ||
      ref.rotation != 0) {
    info["extensions"]["KHR_texture_transform"] = {{"offset", {ref.offset.x, ref.offset.y}},
                                                   {"scale", {ref.scale.x, ref.scale.y}},
                                                   {"rotation", ref.rotation}};
    used->insert("KHR_texture_transform");
  }
  return info;
}

int WrapCode(Wrap w) {
  return w == Wrap::kClamp ? 33071 : (w == Wrap::kMirror ? 33648 : 10497);
}

}  // namespace

void WriteGlb(const Scene& scene, const fs::path& path) {
  scene.Check();
  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", "codedvo scene export"}};
  json views = json::array(), accessors = json::array(), images = json::array();
  json textures = json::array(), samplers = json::array(), materials = json::array();
  std::set<std::string> used;
  BinWriter bin;
  CreateFolder(path.parent_path().empty() ? fs::path(".") : path.parent_path());

  // Textures: colour use decides the PNG transfer function.
  std::vector<int> srgb_use(scene.textures.size(), 0);
  for (const Material& m : scene.materials) {
    if (m.base_color_texture.Valid()) srgb_use[m.base_color_texture.texture] |= 1;
    if (m.emission_texture.Valid()) srgb_use[m.emission_texture.texture] |= 1;
    if (m.metallic_roughness_texture.Valid()) srgb_use[m.metallic_roughness_texture.texture] |= 2;
  }
  for (size_t t = 0; t < scene.textures.size(); ++t) {
    const Texture& tex = scene.textures[t];
    const std::string png = EncodePng(tex, srgb_use[t] != 2, path);
    const int view = bin.AddView(png.data(), png.size(), &views);
    images.push_back({{"bufferView", view}, {"mimeType", "image/png"}, {"name", tex.name}});
    samplers.push_back({{"wrapS", WrapCode(tex.wrap_s)},
                        {"wrapT", WrapCode(tex.wrap_t)},
                        {"magFilter", tex.nearest ? 9728 : 9729}});
    textures.push_back({{"source", t}, {"sampler", t}});
  }
  for (const Material& m : scene.materials) {
    json g = {{"name", m.name}, {"doubleSided", m.double_sided}};
    json pbr = {{"baseColorFactor", {m.base_color.x, m.base_color.y, m.base_color.z, 1.0}},
                {"metallicFactor", m.metallic},
                {"roughnessFactor", m.roughness}};
    if (m.base_color_texture.Valid())
      pbr["baseColorTexture"] =
          TextureInfoJson(m.base_color_texture, m.base_color_texture.texture, &used);
    if (m.metallic_roughness_texture.Valid())
      pbr["metallicRoughnessTexture"] = TextureInfoJson(
          m.metallic_roughness_texture, m.metallic_roughness_texture.texture, &used);
    g["pbrMetallicRoughness"] = pbr;
    const float strength = MaxComponent(m.emission);
    if (strength > 0.0f) {
      const float factor_scale = strength > 1.0f ? strength : 1.0f;
      const Vec3f factor = m.emission / factor_scale;
      g["emissiveFactor"] = {factor.x, factor.y, factor.z};
      if (factor_scale > 1.0f) {
        g["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", factor_scale}};
        used.insert("KHR_materials_emissive_strength");
      }
    }
    if (m.emission_texture.Valid())
      g["emissiveTexture"] = TextureInfoJson(m.emission_texture, m.emission_texture.texture, &used);
    materials.push_back(g);
  }

  // Geometry: one primitive per material, vertices re-indexed per primitive.
  std::vector<std::vector<uint32_t>> by_material(scene.materials.size());
  for (size_t t = 0; t < scene.triangles.size(); ++t)
    by_material[scene.triangles[t].material].push_back(static_cast<uint32_t>(t));
  json primitives = json::array();
  for (size_t m = 0; m < by_material.size(); ++m) {
    if (by_material[m].empty()) continue;
    std::map<uint32_t, uint32_t> remap;
    std::vector<float> pos, nrm, uv;
    std::vector<uint32_t> indices;
    Vec3f lo = scene.positions[scene.triangles[by_material[m][0]].v[0]], hi = lo;
    for (uint32_t t : by_material[m]) {
      for (uint32_t v : scene.triangles[t].v) {
        auto [it, inserted] = remap.emplace(v, static_cast<uint32_t>(remap.size()));
        if (inserted) {
          const Vec3f p = scene.positions[v], n = scene.normals[v];
          pos.insert(pos.end(), {p.x, p.y, p.z});
          nrm.insert(nrm.end(), {n.x, n.y, n.z});
          uv.insert(uv.end(), {scene.uvs[v].x, scene.uvs[v].y});
          lo = Min(lo, p);
          hi = Max(hi, p);
        }
        indices.push_back(it->second);
      }
    }
    const size_t count = remap.size();
    const int pv = bin.AddView(pos.data(), pos.size() * 4, &views, 34962);
    const int nv = bin.AddView(nrm.data(), nrm.size() * 4, &views, 34962);
    const int tv = bin.AddView(uv.data(), uv.size() * 4, &views, 34962);
    const int iv = bin.AddView(indices.data(), indices.size() * 4, &views, 34963);
    const int base = static_cast<int>(accessors.size());
    accessors.push_back({{"bufferView", pv},
                         {"componentType", 5126},
                         {"count", count},
                         {"type", "VEC3"},
                         {"min", {lo.x, lo.y, lo.z}},
                         {"max", {hi.x, hi.y, hi.z}}});
    accessors.push_back(
        {{"bufferView", nv}, {"componentType", 5126}, {"count", count}, {"type", "VEC3"}});
    accessors.push_back(
        {{"bufferView", tv}, {"componentType", 5126}, {"count", count}, {"type", "VEC2"}});
    accessors.push_back({{"bufferView", iv},
                         {"componentType", 5125},
                         {"count", indices.size()},
                         {"type", "SCALAR"}});
    primitives.push_back(
        {{"attributes", {{"POSITION", base}, {"NORMAL", base + 1}, {"TEXCOORD_0", base + 2}}},
         {"indices", base + 3},
         {"material", m},
         {"mode", 4}});
  }
  json nodes = json::array();
  nodes.push_back({{"name", "scene"}, {"mesh", 0}});
  json root_children = json::array({0});
  if (!scene.lights.empty()) {
    json lights = json::array();
    for (const Light& l : scene.lights) {
      const float intensity = std::max(MaxComponent(l.intensity), 1e-12f);
      json g = {{"name", l.name},
                {"color",
                 {l.intensity.x / intensity, l.intensity.y / intensity, l.intensity.z / intensity}},
                {"intensity", intensity}};
      g["type"] = EnumName(kLightTypeNames, l.type);
      if (l.type == Light::Type::kSpot)
        g["spot"] = {{"innerConeAngle", l.inner_cone_rad}, {"outerConeAngle", l.outer_cone_rad}};
      lights.push_back(g);
      // Rotation taking -Z to the light's direction (shortest arc).
      const Vec3f from = {0, 0, -1}, to = Normalize(l.direction);
      Vec3f axis = Cross(from, to);
      float w = 1.0f + Dot(from, to);
      if (w < 1e-6f) {
        axis = {0, 1, 0};
        w = 0;
      }
      const float norm = std::sqrt(Dot(axis, axis) + w * w);
      nodes.push_back({{"name", l.name.empty() ? "light" : l.name},
                       {"translation", {l.position.x, l.position.y, l.position.z}},
                       {"rotation", {axis.x / norm, axis.y / norm, axis.z / norm, w / norm}},
                       {"extensions", {{"KHR_lights_punctual", {{"light", lights.size() - 1}}}}}});
      root_children.push_back(nodes.size() - 1);
    }
    doc["extensions"]["KHR_lights_punctual"] = {{"lights", lights}};
    used.insert("KHR_lights_punctual");
  }
  doc["scene"] = 0;
  doc["scenes"] = {{{"nodes", root_children}}};
  doc["nodes"] = nodes;
  doc["meshes"] = {{{"name", scene.name}, {"primitives", primitives}}};
  doc["accessors"] = accessors;
  doc["bufferViews"] = views;
  doc["materials"] = materials;
  if (!images.empty()) {
    doc["images"] = images;
    doc["samplers"] = samplers;
    doc["textures"] = textures;
  }
  if (!used.empty()) doc["extensionsUsed"] = std::vector<std::string>(used.begin(), used.end());
  std::string& data = bin.bytes();
  while (data.size() % 4)
    data.push_back('\0');
  doc["buffers"] = {{{"byteLength", data.size()}}};
  std::string text = doc.dump();
  while (text.size() % 4)
    text.push_back(' ');

  std::string glb;
  const auto put32 = [&glb](uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  glb.append("glTF", 4);
  put32(2);
  put32(static_cast<uint32_t>(12 + 8 + text.size() + 8 + data.size()));
  put32(static_cast<uint32_t>(text.size()));
  glb.append("JSON", 4);
  glb += text;
  put32(static_cast<uint32_t>(data.size()));
  glb.append("BIN\0", 4);
  glb += data;
  WriteFileAtomically(path, [&glb, &path](const fs::path& temp) {
    std::ofstream out(temp, std::ios::binary);
    out.write(glb.data(), static_cast<std::streamsize>(glb.size()));
    if (!out) ThrowFileError(path, "could not write");
  });
}

}  // namespace codedvo::scenes
