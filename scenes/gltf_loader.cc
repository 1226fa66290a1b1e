// glTF 2.0 loading (Khronos glTF 2.0 specification; extension specs KHR_lights_punctual,
// KHR_texture_transform, KHR_materials_emissive_strength, KHR_materials_transmission,
// KHR_mesh_quantization, EXT_meshopt_compression). Node transforms compose as M = T * R * S
// (spec 3.5.3); normals transform by the inverse transpose of M's upper 3x3, and a negative
// determinant flips the winding. Colour textures are sRGB-decoded (IEC 61966-2-1).
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include "scenes/gltf_loader.h"

#include <tiny_gltf.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include <meshoptimizer.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/limits.h"
#include "core/png_codec.h"
#include "core/srgb.h"

namespace codedvo::scenes {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kSupportedExtensions = {
    "KHR_lights_punctual",       "KHR_texture_transform",   "KHR_materials_emissive_strength",
    "KHR_mesh_quantization",     "EXT_meshopt_compression", "KHR_meshopt_compression",
    "KHR_materials_transmission"};

// Stores width x height pixels of channels interleaved values (Y, YA, RGB or RGBA) in image as
// float RGBA: grey is copied to R, G and B, a missing alpha is 1 (bits = 32 marks this layout).
void StoreRgba(const float* values, int width, int height, int channels, tinygltf::Image* image) {
  const size_t pixels = static_cast<size_t>(width) * height;
  std::vector<float> rgba(pixels * 4, 1.0f);
  for (size_t p = 0; p < pixels; ++p) {
    const float* src = &values[p * channels];
    float* dst = &rgba[p * 4];
    if (channels >= 3) {
      for (int c = 0; c < 3; ++c)
        dst[c] = src[c];
      if (channels >= 4) dst[3] = src[3];
    } else {
      dst[0] = dst[1] = dst[2] = src[0];
      if (channels == 2) dst[3] = src[1];
    }
  }
  image->width = width;
  image->height = height;
  image->component = 4;
  image->bits = 32;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_FLOAT;
  image->image.resize(rgba.size() * sizeof(float));
  std::memcpy(image->image.data(), rgba.data(), image->image.size());
}

// Decodes a JPEG with OpenImageIO into float RGBA. False with the reason appended to *err.
bool DecodeJpeg(const std::string& label, const unsigned char* bytes, int size,
                tinygltf::Image* image, std::string* err) {
  OIIO::Filesystem::IOMemReader reader(bytes, static_cast<size_t>(size));
  auto input = OIIO::ImageInput::open("image.jpg", nullptr, &reader);
  if (!input) {
    if (err) *err += label + " could not be decoded (" + OneLine(OIIO::geterror()) + ")\n";
    return false;
  }
  const OIIO::ImageSpec spec = input->spec();
  try {
    CheckImageSize(label, "the texture", spec.width, spec.height, spec.nchannels);
  } catch (const Error& e) {
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
  std::vector<float> raw(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  if (!input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, raw.data())) {
    if (err) *err += label + " could not be decoded (" + OneLine(input->geterror()) + ")\n";
    return false;
  }
  StoreRgba(raw.data(), spec.width, spec.height, spec.nchannels, image);
  return true;
}

// Decodes an embedded or external image into float RGBA (tinygltf calls this for every image):
// JPEGs with OpenImageIO, everything else as a PNG with DecodePng, so that a damaged PNG gives
// one message and libpng prints nothing. Alpha is kept as stored, never premultiplied: PNG
// colour is unassociated with alpha, and TextureIndex sRGB-decodes the stored colour.
bool DecodeImage(tinygltf::Image* image, const int image_index, std::string* err, std::string*, int,
                 int, const unsigned char* bytes, int size, void*) {
  const std::string label = "image[" + std::to_string(image_index) + "] '" +
                            (image->uri.empty() ? image->name : image->uri) + "'";
  if (size >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8)
    return DecodeJpeg(label, bytes, size, image, err);
  try {
    const Image png =
        DecodePng(bytes, static_cast<size_t>(std::max(size, 0)), label, nullptr, "the texture");
    StoreRgba(png.pixels.data(), png.width, png.height, png.channels, image);
    return true;
  } catch (const Error& e) {
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
}

// EXT_meshopt_compression fallback buffers may have no uri, which tinygltf rejects; give them
// a 4-byte data URI (their bufferViews are decoded from the compressed buffer instead).
std::string PatchMeshoptFallbacks(const std::string& json_text, const fs::path& path) {
  nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, false);
  if (doc.is_discarded() || !doc.contains("buffers")) return json_text;
  bool changed = false;
  for (auto& buffer : doc["buffers"]) {
    if (buffer.contains("uri") || !buffer.contains("extensions")) continue;
    const auto& ext = buffer["extensions"];
    if (!ext.contains("EXT_meshopt_compression") && !ext.contains("KHR_meshopt_compression"))
      continue;
    buffer["uri"] = "data:application/octet-stream;base64,AAAAAA==";
    buffer["byteLength"] = 4;
    changed = true;
  }
  return changed ? doc.dump() : json_text;
}

uint32_t ReadU32(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

// Rebuilds a .glb with its JSON chunk passed through PatchMeshoptFallbacks.
std::string PatchGlb(const std::string& bytes, const fs::path& path) {
  if (bytes.size() < 20) return bytes;
  const uint32_t json_length = ReadU32(bytes, 12);
  if (20ull + json_length > bytes.size()) return bytes;
  std::string json_text = bytes.substr(20, json_length);
  if (json_text.find("meshopt_compression") == std::string::npos) return bytes;
  std::string patched = PatchMeshoptFallbacks(json_text, path);
  while (patched.size() % 4)
    patched += ' ';
  std::string rest = bytes.substr(20 + json_length);
  std::string out(12, '\0');
  std::memcpy(&out[0], bytes.data(), 8);
  const uint32_t chunk_length = static_cast<uint32_t>(patched.size());
  const uint32_t total = static_cast<uint32_t>(12 + 8 + patched.size() + rest.size());
  std::memcpy(&out[8], &total, 4);
  out.append(reinterpret_cast<const char*>(&chunk_length), 4);
  out.append("JSON", 4);
  out += patched;
  out += rest;
  return out;
}

tinygltf::Model ParseModel(const fs::path& path) {
  if (!fs::exists(path)) ThrowFileError(path, "no such file");
  const std::string bytes = ReadTextFile(path);
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  const std::string base_dir = path.parent_path().string();
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&DecodeImage, nullptr);
  tinygltf::Model model;
  std::string err;
  std::string warn;
  bool ok = false;
  const bool meshopt = bytes.find("meshopt_compression") != std::string::npos;
  if (binary) {
    if (bytes.size() < 12 || ReadU32(bytes, 8) > bytes.size())
      ThrowFileError(path, "truncated .glb (header length " +
                               std::to_string(bytes.size() >= 12 ? ReadU32(bytes, 8) : 0) +
                               " bytes, file " + std::to_string(bytes.size()) + " bytes)");
    if (bytes.size() >= 20) CheckJsonDepth(bytes.substr(20, ReadU32(bytes, 12)), path.string());
    const std::string data = meshopt ? PatchGlb(bytes, path) : bytes;
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                     reinterpret_cast<const unsigned char*>(data.data()),
                                     static_cast<unsigned int>(data.size()), base_dir);
  } else {
    CheckJsonDepth(bytes, path.string());
    const std::string text = meshopt ? PatchMeshoptFallbacks(bytes, path) : bytes;
    ok = loader.LoadASCIIFromString(&model, &err, &warn, text.data(),
                                    static_cast<unsigned int>(text.size()), base_dir);
  }
  if (!ok || !err.empty()) {
    std::string first = err.substr(0, err.find('\n'));
    if (first.empty()) first = "not a valid glTF file";
    ThrowFileError(path, "glTF: " + first);
  }
  return model;
}

void CheckExtensions(const tinygltf::Model& model, const fs::path& path,
                     std::vector<std::string>* warnings) {
  for (const std::string& ext : model.extensionsRequired)
    if (!kSupportedExtensions.count(ext))
      ThrowFileError(path, "required glTF extension " + ext + " is not supported");
  for (const std::string& ext : model.extensionsUsed)
    if (!kSupportedExtensions.count(ext))
      warnings->push_back(path.string() + ": optional glTF extension " + ext +
                          " is not supported; ignored");
}

// Decodes every EXT_meshopt_compression bufferView into a new buffer and points the view at it.
void DecodeMeshopt(tinygltf::Model* model, const fs::path& path) {
  for (size_t i = 0; i < model->bufferViews.size(); ++i) {
    tinygltf::BufferView& view = model->bufferViews[i];
    auto it = view.extensions.find("EXT_meshopt_compression");
    if (it == view.extensions.end()) it = view.extensions.find("KHR_meshopt_compression");
    if (it == view.extensions.end()) continue;
    const tinygltf::Value& ext = it->second;
    const int buffer = ext.Get("buffer").GetNumberAsInt();
    const size_t offset = ext.Has("byteOffset") ? ext.Get("byteOffset").GetNumberAsInt() : 0;
    const size_t length = ext.Get("byteLength").GetNumberAsInt();
    const size_t stride = ext.Get("byteStride").GetNumberAsInt();
    const size_t count = ext.Get("count").GetNumberAsInt();
    const std::string mode = ext.Get("mode").Get<std::string>();
    const std::string filter = ext.Has("filter") ? ext.Get("filter").Get<std::string>() : "NONE";
    const std::string where = "meshopt bufferView " + std::to_string(i);
    if (buffer < 0 || buffer >= static_cast<int>(model->buffers.size()) ||
        offset + length > model->buffers[buffer].data.size() || stride == 0)
      ThrowFileError(path, where + " reads outside its buffer (truncated file?)");
    if (count > static_cast<size_t>(kMaxMeshElements) || stride > 256)
      ThrowFileError(path, where + " has " + std::to_string(count) + " elements of " +
                               std::to_string(stride) + " bytes, above the limit of " +
                               std::to_string(kMaxMeshElements) + " elements of 256 bytes");
    const unsigned char* src = model->buffers[buffer].data.data() + offset;
    std::vector<unsigned char> out(count * stride);
    int rc = -1;
    if (mode == "ATTRIBUTES")
      rc = meshopt_decodeVertexBuffer(out.data(), count, stride, src, length);
    else if (mode == "TRIANGLES")
      rc = meshopt_decodeIndexBuffer(out.data(), count, stride, src, length);
    else if (mode == "INDICES")
      rc = meshopt_decodeIndexSequence(out.data(), count, stride, src, length);
    else
      ThrowFileError(path, where + " has unknown mode " + mode);
    if (rc != 0) ThrowFileError(path, where + " could not be decoded (corrupt data)");
    if (filter == "OCTAHEDRAL")
      meshopt_decodeFilterOct(out.data(), count, stride);
    else if (filter == "QUATERNION")
      meshopt_decodeFilterQuat(out.data(), count, stride);
    else if (filter == "EXPONENTIAL")
      meshopt_decodeFilterExp(out.data(), count, stride);
    else if (filter != "NONE")
      ThrowFileError(path, where + " has unknown filter " + filter);
    tinygltf::Buffer decoded;
    decoded.data = std::move(out);
    model->buffers.push_back(std::move(decoded));
    view.buffer = static_cast<int>(model->buffers.size()) - 1;
    view.byteOffset = 0;
    view.byteLength = count * stride;
  }
}

// One accessor element component, honouring normalized integers (spec 3.11). Double, so that
// 32-bit indices above 2^24 stay exact.
double ComponentValue(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *p / 255.0f : static_cast<float>(*p);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const int8_t v = static_cast<int8_t>(*p);
      return normalized ? std::max(v / 127.0f, -1.0f) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0f : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0f, -1.0f) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default:
      return 0.0f;
  }
}

struct AccessorData {
  size_t count = 0;
  int components = 0;
  std::vector<double> values;  // count * components.
};

// length bytes of bufferView view_index from offset on, bounds-checked against the view and its
// buffer.
const unsigned char* ViewBytes(const tinygltf::Model& model, int view_index, size_t offset,
                               size_t length, const fs::path& path, const std::string& where) {
  if (view_index < 0 || view_index >= static_cast<int>(model.bufferViews.size()))
    ThrowFileError(path, where + " refers to a missing bufferView");
  const tinygltf::BufferView& view = model.bufferViews[view_index];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size()))
    ThrowFileError(path, where + " refers to a missing buffer");
  const tinygltf::Buffer& buffer = model.buffers[view.buffer];
  if (offset + length > view.byteLength || view.byteOffset + offset + length > buffer.data.size())
    ThrowFileError(path, where + " reads past the end of its buffer (truncated file?)");
  return buffer.data.data() + view.byteOffset + offset;
}

// Sparse substitution (glTF 2.0 spec 3.6.2.3): element indices[i] takes values[i], on top of the
// dense data (or zeros when the accessor has no bufferView). Morph-target deltas and edited
// positions are stored this way.
void ApplySparse(const tinygltf::Model& model, const tinygltf::Accessor& acc, int component_size,
                 AccessorData* data, const fs::path& path, const std::string& where) {
  const auto& sparse = acc.sparse;
  if (sparse.count < 1 || static_cast<size_t>(sparse.count) > data->count)
    ThrowFileError(path, where + ": sparse count " + std::to_string(sparse.count) +
                             " is not in [1, " + std::to_string(data->count) + "]");
  const int index_type = sparse.indices.componentType;
  if (index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
      index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    ThrowFileError(path, where + ": sparse indices must be unsigned byte, short or int");
  const size_t count = static_cast<size_t>(sparse.count);
  const size_t index_size = static_cast<size_t>(tinygltf::GetComponentSizeInBytes(index_type));
  const size_t element = static_cast<size_t>(component_size) * data->components;
  const unsigned char* indices =
      ViewBytes(model, sparse.indices.bufferView, sparse.indices.byteOffset, count * index_size,
                path, where + " (sparse indices)");
  const unsigned char* values = ViewBytes(model, sparse.values.bufferView, sparse.values.byteOffset,
                                          count * element, path, where + " (sparse values)");
  for (size_t i = 0; i < count; ++i) {
    const size_t k =
        static_cast<size_t>(ComponentValue(indices + i * index_size, index_type, false));
    if (k >= data->count)
      ThrowFileError(path, where + ": sparse index " + std::to_string(k) + " is out of range");
    for (int c = 0; c < data->components; ++c)
      data->values[k * data->components + c] = ComponentValue(
          values + i * element + c * component_size, acc.componentType, acc.normalized);
  }
}

// The accessor's element stride in bytes: its bufferView's byteStride, or the element size for
// tightly packed data. Throws if the count exceeds kMaxMeshElements or the stride is smaller
// than the element (glTF 2.0 spec 3.6.2.4: elements must not overlap).
size_t AccessorStride(const tinygltf::Model& model, const tinygltf::Accessor& acc, size_t element,
                      const fs::path& path, const std::string& where) {
  if (acc.count > static_cast<size_t>(kMaxMeshElements))
    ThrowFileError(path, where + " has " + std::to_string(acc.count) +
                             " elements, above the limit of " + std::to_string(kMaxMeshElements));
  if (acc.bufferView < 0) return element;
  if (acc.bufferView >= static_cast<int>(model.bufferViews.size()))
    ThrowFileError(path, where + " refers to a missing bufferView");
  const size_t byte_stride = model.bufferViews[acc.bufferView].byteStride;
  if (byte_stride != 0 && byte_stride < element)
    ThrowFileError(path, where + ": bufferView " + std::to_string(acc.bufferView) +
                             " has byteStride " + std::to_string(byte_stride) +
                             ", smaller than the accessor's " + std::to_string(element) +
                             "-byte element");
  return byte_stride ? byte_stride : element;
}

AccessorData ReadAccessor(const tinygltf::Model& model, int index, const fs::path& path) {
  const std::string where = "accessor " + std::to_string(index);
  if (index < 0 || index >= static_cast<int>(model.accessors.size()))
    ThrowFileError(path, where + " does not exist");
  const tinygltf::Accessor& acc = model.accessors[index];
  AccessorData data;
  data.count = acc.count;
  data.components = tinygltf::GetNumComponentsInType(acc.type);
  const int component_size = tinygltf::GetComponentSizeInBytes(acc.componentType);
  if (data.components <= 0 || component_size <= 0)
    ThrowFileError(path, where + " has an unknown type");
  const size_t element = static_cast<size_t>(component_size) * data.components;
  const size_t stride = AccessorStride(model, acc, element, path, where);
  // Bounds first, then the allocation.
  const unsigned char* bytes = acc.bufferView >= 0 && data.count > 0
                                   ? ViewBytes(model, acc.bufferView, acc.byteOffset,
                                               (data.count - 1) * stride + element, path, where)
                                   : nullptr;
  data.values.assign(data.count * data.components, 0.0);
  if (bytes) {
    for (size_t i = 0; i < data.count; ++i)
      for (int c = 0; c < data.components; ++c)
        data.values[i * data.components + c] = ComponentValue(
            bytes + i * stride + c * component_size, acc.componentType, acc.normalized);
  }
  // Without a bufferView the data is all zeros (spec 3.6.2.3) unless sparse values replace some.
  if (acc.sparse.isSparse) ApplySparse(model, acc, component_size, &data, path, where);
  return data;
}

// Every bufferView lies inside its buffer (spec 3.6.1: byteOffset + byteLength <= the buffer's
// byteLength); a view past the end is a truncated or corrupt file even if no accessor reads the
// missing bytes.
void CheckBufferViews(const tinygltf::Model& model, const fs::path& path) {
  for (size_t i = 0; i < model.bufferViews.size(); ++i) {
    const tinygltf::BufferView& view = model.bufferViews[i];
    const std::string where = "bufferView " + std::to_string(i);
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size()))
      ThrowFileError(path, where + " refers to a missing buffer");
    const size_t size = model.buffers[view.buffer].data.size();
    if (view.byteOffset > size || view.byteLength > size - view.byteOffset)
      ThrowFileError(path, where + " (bytes " + std::to_string(view.byteOffset) + ".." +
                               std::to_string(view.byteOffset + view.byteLength) +
                               ") runs past the end of buffer " + std::to_string(view.buffer) +
                               " (" + std::to_string(size) + " bytes)");
  }
}

Eigen::Matrix4d NodeMatrix(const tinygltf::Node& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        m(r, c) = node.matrix[c * 4 + r];
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3)
    t.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4)
    t.rotate(
        Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2])
            .normalized());
  if (node.scale.size() == 3) t.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return t.matrix();
}

Vec3f ToVec(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

class Builder {
 public:
  Builder(const tinygltf::Model& model, const fs::path& path, Scene* scene)
      : model_(model), path_(path), scene_(scene) {}

  void AddNode(int index, const Eigen::Matrix4d& parent, int depth) {
    if (index < 0 || index >= static_cast<int>(model_.nodes.size()))
      ThrowFileError(path_, "node " + std::to_string(index) + " does not exist");
    if (depth > 256) ThrowFileError(path_, "node hierarchy is cyclic or deeper than 256");
    const tinygltf::Node& node = model_.nodes[index];
    const Eigen::Matrix4d world = parent * NodeMatrix(node);
    if (node.mesh >= 0) AddMesh(node.mesh, world);
    auto light = node.extensions.find("KHR_lights_punctual");
    if (light != node.extensions.end() && light->second.Has("light"))
      AddLight(light->second.Get("light").GetNumberAsInt(), world);
    for (int child : node.children)
      AddNode(child, world, depth + 1);
  }

  int skipped_primitives() const { return skipped_; }
  // Triangle primitives whose index count is not a multiple of 3.
  int ragged_primitives() const { return ragged_; }

 private:
  void AddMesh(int mesh_index, const Eigen::Matrix4d& world) {
    if (mesh_index >= static_cast<int>(model_.meshes.size()))
      ThrowFileError(path_, "mesh " + std::to_string(mesh_index) + " does not exist");
    for (const tinygltf::Primitive& prim : model_.meshes[mesh_index].primitives) {
      if (prim.mode >= 0 && prim.mode <= 3) {
        ++skipped_;
        continue;
      }
      AddPrimitive(prim, world);
    }
  }

  std::vector<uint32_t> TriangleIndices(const tinygltf::Primitive& prim, size_t vertex_count) {
    std::vector<uint32_t> raw;
    if (prim.indices >= 0) {
      CheckIndexAccessor(prim.indices);
      const AccessorData idx = ReadAccessor(model_, prim.indices, path_);
      for (double v : idx.values) {
        if (v < 0 || v >= static_cast<double>(vertex_count))
          ThrowFileError(path_, "a vertex index is out of range");
        raw.push_back(static_cast<uint32_t>(v));
      }
    } else {
      for (size_t i = 0; i < vertex_count; ++i)
        raw.push_back(static_cast<uint32_t>(i));
    }
    std::vector<uint32_t> tris;
    if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 2; i < raw.size(); ++i) {
        const bool odd = i % 2;
        tris.insert(tris.end(), {raw[i - 2], odd ? raw[i] : raw[i - 1], odd ? raw[i - 1] : raw[i]});
      }
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      for (size_t i = 2; i < raw.size(); ++i)
        tris.insert(tris.end(), {raw[0], raw[i - 1], raw[i]});
    } else {
      // glTF-Validator's MESH_PRIMITIVE_INCOMPATIBLE_MODE is a warning: drop the trailing
      // indices and say so.
      if (raw.size() % 3) ++ragged_;
      raw.resize(raw.size() / 3 * 3);
      tris = raw;
    }
    return tris;
  }

  // Indices must be unsigned byte, short or int scalars (glTF 2.0 spec 3.7.2.1).
  void CheckIndexAccessor(int index) const {
    if (index >= static_cast<int>(model_.accessors.size()))
      ThrowFileError(path_, "accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& acc = model_.accessors[index];
    const int type = acc.componentType;
    if (acc.type != TINYGLTF_TYPE_SCALAR || (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                                             type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                                             type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      ThrowFileError(path_, "accessor " + std::to_string(index) +
                                " holds a primitive's indices but is not an unsigned byte, short "
                                "or int scalar (componentType " +
                                std::to_string(type) + ")");
  }

  void AddPrimitive(const tinygltf::Primitive& prim, const Eigen::Matrix4d& world) {
    auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) ThrowFileError(path_, "a primitive has no POSITION");
    const AccessorData pos = ReadAccessor(model_, pos_it->second, path_);
    if (pos.components != 3) ThrowFileError(path_, "POSITION is not a VEC3 accessor");
    AccessorData nrm;
    auto nrm_it = prim.attributes.find("NORMAL");
    if (nrm_it != prim.attributes.end()) nrm = ReadAccessor(model_, nrm_it->second, path_);
    AccessorData uv;
    auto uv_it = prim.attributes.find("TEXCOORD_0");
    if (uv_it != prim.attributes.end()) uv = ReadAccessor(model_, uv_it->second, path_);
    AccessorData tan;
    auto tan_it = prim.attributes.find("TANGENT");
    if (tan_it != prim.attributes.end()) tan = ReadAccessor(model_, tan_it->second, path_);
    if ((nrm.count && nrm.count != pos.count) || (uv.count && uv.count != pos.count) ||
        (tan.count && tan.count != pos.count))
      ThrowFileError(path_, "a primitive's attributes differ in count");
    if (tan.count && tan.components != 4) ThrowFileError(path_, "TANGENT is not a VEC4 accessor");
    const std::vector<uint32_t> tris = TriangleIndices(prim, pos.count);

    const Eigen::Matrix3d linear = world.topLeftCorner<3, 3>();
    const Eigen::Matrix3d normal_matrix = linear.inverse().transpose();
    const bool flip = linear.determinant() < 0.0;
    const uint32_t base = static_cast<uint32_t>(scene_->positions.size());
    for (size_t i = 0; i < pos.count; ++i) {
      const Eigen::Vector3d p(pos.values[i * 3], pos.values[i * 3 + 1], pos.values[i * 3 + 2]);
      scene_->positions.push_back(ToVec((world * p.homogeneous()).head<3>()));
      Vec3f n;
      if (nrm.count && nrm.components >= 3) {
        const Eigen::Vector3d m(nrm.values[i * nrm.components], nrm.values[i * nrm.components + 1],
                                nrm.values[i * nrm.components + 2]);
        n = Normalize(ToVec(normal_matrix * m));
      }
      scene_->normals.push_back(n);
      Vec2f t;
      if (uv.count && uv.components >= 2)
        t = {static_cast<float>(uv.values[i * uv.components]),
             static_cast<float>(uv.values[i * uv.components + 1])};
      scene_->uvs.push_back(t);
      if (tan.count) {
        // Tangents transform with the model matrix; a mirroring one flips the handedness.
        const Eigen::Vector3d d(tan.values[i * 4], tan.values[i * 4 + 1], tan.values[i * 4 + 2]);
        scene_->tangents.push_back(Normalize(ToVec(linear * d)));
        scene_->tangent_signs.push_back((tan.values[i * 4 + 3] < 0) != flip ? -1.0f : 1.0f);
      } else {
        scene_->tangents.push_back({});
        scene_->tangent_signs.push_back(1.0f);
      }
    }
    const int material = MaterialIndex(prim.material);
    const size_t first_triangle = scene_->triangles.size();
    for (size_t i = 0; i + 2 < tris.size(); i += 3) {
      Triangle t;
      t.v = {base + tris[i], base + (flip ? tris[i + 2] : tris[i + 1]),
             base + (flip ? tris[i + 1] : tris[i + 2])};
      t.material = material;
      scene_->triangles.push_back(t);
    }
    if (!nrm.count) ComputeNormals(base, tris, flip);
    if (!tan.count) ComputeTangents(base, first_triangle);
  }

  // Per-vertex tangents from the texture coordinates (Lengyel, "Computing Tangent Space Basis
  // Vectors for an Arbitrary Mesh", 2001) for a primitive without TANGENT: dP/du accumulated
  // over the vertex's triangles, made orthogonal to the normal; the sign makes the bitangent
  // follow -dP/dv. The primitive's vertices start at base and its triangles at first_triangle.
  void ComputeTangents(uint32_t base, size_t first_triangle) {
    const auto& P = scene_->positions;
    const auto& UV = scene_->uvs;
    const size_t n = P.size() - base;
    std::vector<Vec3f> du(n), dv(n);
    for (size_t k = first_triangle; k < scene_->triangles.size(); ++k) {
      const auto& v = scene_->triangles[k].v;
      const Vec3f e1 = P[v[1]] - P[v[0]], e2 = P[v[2]] - P[v[0]];
      const Vec2f t1 = {UV[v[1]].x - UV[v[0]].x, UV[v[1]].y - UV[v[0]].y};
      const Vec2f t2 = {UV[v[2]].x - UV[v[0]].x, UV[v[2]].y - UV[v[0]].y};
      const float det = t1.x * t2.y - t2.x * t1.y;
      if (std::fabs(det) < 1e-20f) continue;
      const Vec3f s_dir = (e1 * t2.y - e2 * t1.y) / det, t_dir = (e2 * t1.x - e1 * t2.x) / det;
      for (uint32_t i : v) {
        du[i - base] += s_dir;
        dv[i - base] += t_dir;
      }
    }
    for (size_t i = 0; i < n; ++i) {
      const Vec3f nrm = scene_->normals[base + i];
      const Vec3f t = Normalize(du[i] - nrm * Dot(nrm, du[i]));
      scene_->tangents[base + i] = t;
      scene_->tangent_signs[base + i] = Dot(Cross(nrm, t), dv[i]) > 0.0f ? -1.0f : 1.0f;
    }
  }

  // Area-weighted vertex normals for a primitive without NORMAL.
  void ComputeNormals(uint32_t base, const std::vector<uint32_t>& tris, bool flip) {
    auto& P = scene_->positions;
    auto& N = scene_->normals;
    for (size_t i = 0; i + 2 < tris.size(); i += 3) {
      const uint32_t a = base + tris[i], b = base + tris[i + 1], c = base + tris[i + 2];
      Vec3f n = Cross(P[b] - P[a], P[c] - P[a]);
      if (flip) n = -n;
      N[a] += n;
      N[b] += n;
      N[c] += n;
    }
    for (size_t i = base; i < N.size(); ++i)
      N[i] = Normalize(N[i]);
  }

  // KHR_materials_transmission: transmissionFactor and transmissionTexture (R, linear).
  void ReadTransmission(const tinygltf::Material& g, Material* m) {
    const auto it = g.extensions.find("KHR_materials_transmission");
    if (it == g.extensions.end()) return;
    const tinygltf::Value& ext = it->second;
    if (ext.Has("transmissionFactor"))
      m->transmission = static_cast<float>(ext.Get("transmissionFactor").GetNumberAsDouble());
    if (!ext.Has("transmissionTexture")) return;
    const tinygltf::Value& tex = ext.Get("transmissionTexture");
    tinygltf::TextureInfo info;
    info.index = tex.Has("index") ? tex.Get("index").GetNumberAsInt() : -1;
    info.texCoord = tex.Has("texCoord") ? tex.Get("texCoord").GetNumberAsInt() : 0;
    if (tex.Has("extensions"))
      for (const std::string& key : tex.Get("extensions").Keys())
        info.extensions[key] = tex.Get("extensions").Get(key);
    m->transmission_texture = TextureSlot(info, false);
  }

  TextureRef TextureSlot(const tinygltf::TextureInfo& info, bool srgb) {
    TextureRef ref;
    if (info.index < 0) return ref;
    ref.texture = TextureIndex(info.index, srgb);
    auto it = info.extensions.find("KHR_texture_transform");
    if (it != info.extensions.end()) {
      const tinygltf::Value& ext = it->second;
      if (ext.Has("offset") && ext.Get("offset").ArrayLen() == 2)
        ref.offset = {static_cast<float>(ext.Get("offset").Get(0).GetNumberAsDouble()),
                      static_cast<float>(ext.Get("offset").Get(1).GetNumberAsDouble())};
      if (ext.Has("scale") && ext.Get("scale").ArrayLen() == 2)
        ref.scale = {static_cast<float>(ext.Get("scale").Get(0).GetNumberAsDouble()),
                     static_cast<float>(ext.Get("scale").Get(1).GetNumberAsDouble())};
      if (ext.Has("rotation"))
        ref.rotation = static_cast<float>(ext.Get("rotation").GetNumberAsDouble());
    }
    if (info.texCoord != 0) WarnOnce("only TEXCOORD_0 is supported; other texCoord sets use it");
    return ref;
  }

  int TextureIndex(int texture_index, bool srgb) {
    const auto key = std::make_pair(texture_index, srgb);
    auto cached = textures_.find(key);
    if (cached != textures_.end()) return cached->second;
    if (texture_index >= static_cast<int>(model_.textures.size()))
      ThrowFileError(path_, "texture " + std::to_string(texture_index) + " does not exist");
    const tinygltf::Texture& tex = model_.textures[texture_index];
    if (tex.source < 0 || tex.source >= static_cast<int>(model_.images.size()))
      ThrowFileError(path_, "texture " + std::to_string(texture_index) + " has no image");
    const tinygltf::Image& image = model_.images[tex.source];
    const std::string image_name = image.uri.empty() ? image.name : image.uri;
    if (image.image.empty() || image.bits != 32)
      ThrowFileError(path_,
                     "texture image '" + image_name + "' is missing or unreadable" +
                         (image.uri.empty()
                              ? ""
                              : " (looked in " + (path_.parent_path() / image.uri).string() + ")"));
    Texture out;
    out.name = image_name;
    out.width = image.width;
    out.height = image.height;
    out.texels.resize(static_cast<size_t>(image.width) * image.height * 4);
    std::memcpy(out.texels.data(), image.image.data(), out.texels.size() * sizeof(float));
    if (srgb)
      for (size_t i = 0; i < out.texels.size(); ++i)
        if (i % 4 != 3) out.texels[i] = SrgbToLinear(std::clamp(out.texels[i], 0.0f, 1.0f));
    if (tex.sampler >= 0 && tex.sampler < static_cast<int>(model_.samplers.size())) {
      const tinygltf::Sampler& s = model_.samplers[tex.sampler];
      const auto wrap = [](int mode) {
        return mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? Wrap::kClamp
               : mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? Wrap::kMirror
                                                               : Wrap::kRepeat;
      };
      out.wrap_s = wrap(s.wrapS);
      out.wrap_t = wrap(s.wrapT);
      out.nearest = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    scene_->textures.push_back(std::move(out));
    const int index = static_cast<int>(scene_->textures.size()) - 1;
    textures_[key] = index;
    return index;
  }

  int MaterialIndex(int gltf_material) {
    auto cached = materials_.find(gltf_material);
    if (cached != materials_.end()) return cached->second;
    Material m;
    if (gltf_material >= 0) {
      if (gltf_material >= static_cast<int>(model_.materials.size()))
        ThrowFileError(path_, "material " + std::to_string(gltf_material) + " does not exist");
      const tinygltf::Material& g = model_.materials[gltf_material];
      const auto& pbr = g.pbrMetallicRoughness;
      m.name = g.name;
      if (pbr.baseColorFactor.size() >= 3)
        m.base_color = {static_cast<float>(pbr.baseColorFactor[0]),
                        static_cast<float>(pbr.baseColorFactor[1]),
                        static_cast<float>(pbr.baseColorFactor[2])};
      m.base_color_texture = TextureSlot(pbr.baseColorTexture, true);
      m.metallic = static_cast<float>(pbr.metallicFactor);
      m.roughness = static_cast<float>(pbr.roughnessFactor);
      m.metallic_roughness_texture = TextureSlot(pbr.metallicRoughnessTexture, false);
      float strength = 1.0f;
      auto es = g.extensions.find("KHR_materials_emissive_strength");
      if (es != g.extensions.end() && es->second.Has("emissiveStrength"))
        strength = static_cast<float>(es->second.Get("emissiveStrength").GetNumberAsDouble());
      if (g.emissiveFactor.size() == 3)
        m.emission =
            Vec3f{static_cast<float>(g.emissiveFactor[0]), static_cast<float>(g.emissiveFactor[1]),
                  static_cast<float>(g.emissiveFactor[2])} *
            strength;
      tinygltf::TextureInfo emissive;
      emissive.index = g.emissiveTexture.index;
      emissive.texCoord = g.emissiveTexture.texCoord;
      emissive.extensions = g.emissiveTexture.extensions;
      m.emission_texture = TextureSlot(emissive, true);
      tinygltf::TextureInfo normal;
      normal.index = g.normalTexture.index;
      normal.texCoord = g.normalTexture.texCoord;
      normal.extensions = g.normalTexture.extensions;
      m.normal_texture = TextureSlot(normal, false);
      m.normal_scale = static_cast<float>(g.normalTexture.scale);
      ReadTransmission(g, &m);
      m.double_sided = g.doubleSided;
      if (pbr.baseColorFactor.size() == 4) m.alpha = static_cast<float>(pbr.baseColorFactor[3]);
      m.alpha_cutoff = static_cast<float>(g.alphaCutoff);
      if (!g.alphaMode.empty())
        m.alpha_mode =
            ParseNamed(kAlphaModeNames, g.alphaMode, "material '" + g.name + "'", "alphaMode");
    } else {
      m.name = "default";
    }
    scene_->materials.push_back(m);
    const int index = static_cast<int>(scene_->materials.size()) - 1;
    materials_[gltf_material] = index;
    return index;
  }

  void AddLight(int index, const Eigen::Matrix4d& world) {
    if (index < 0 || index >= static_cast<int>(model_.lights.size()))
      ThrowFileError(path_,
                     "KHR_lights_punctual light " + std::to_string(index) + " does not exist");
    const tinygltf::Light& g = model_.lights[index];
    Light l;
    l.name = g.name;
    l.type = ParseNamed(kLightTypeNames, g.type, "light '" + g.name + "'", "type");
    Vec3f color = {1.0f, 1.0f, 1.0f};
    if (g.color.size() == 3)
      color = {static_cast<float>(g.color[0]), static_cast<float>(g.color[1]),
               static_cast<float>(g.color[2])};
    l.intensity = color * static_cast<float>(g.intensity);
    l.position = ToVec(world.topRightCorner<3, 1>());
    l.direction = Normalize(ToVec(world.topLeftCorner<3, 3>() * Eigen::Vector3d(0.0, 0.0, -1.0)));
    l.inner_cone_rad = static_cast<float>(g.spot.innerConeAngle);
    l.outer_cone_rad = static_cast<float>(g.spot.outerConeAngle);
    scene_->lights.push_back(l);
  }

  // The value table names text; throws naming the file and what ("material 'm': alphaMode 'X'
  // is not one of OPAQUE, MASK, BLEND").
  template <typename Enum, size_t N>
  Enum ParseNamed(const EnumEntry<Enum> (&table)[N], const std::string& text,
                  const std::string& owner, const std::string& what) const {
    try {
      return ParseEnum(table, text, what);
    } catch (const Error& e) {
      ThrowFileError(path_, owner + ": " + e.what());
    }
  }

  void WarnOnce(const std::string& message) {
    if (warned_.insert(message).second) scene_->warnings.push_back(path_.string() + ": " + message);
  }

  const tinygltf::Model& model_;
  const fs::path& path_;
  Scene* scene_;
  std::map<std::pair<int, bool>, int> textures_;
  std::map<int, int> materials_;
  std::set<std::string> warned_;
  int skipped_ = 0;
  int ragged_ = 0;
};

}  // namespace

void GltfLoadOptions::Check() const {
  Ensure(std::isfinite(scale) && scale > 0.0,
         "glTF load options: scale must be positive and finite, got " + NumberText(scale));
}

Scene LoadGltfScene(const fs::path& path, const GltfLoadOptions& options) {
  options.Check();
  tinygltf::Model model = ParseModel(path);
  Scene scene;
  scene.name = path.string();
  CheckExtensions(model, path, &scene.warnings);
  DecodeMeshopt(&model, path);
  CheckBufferViews(model, path);
  Builder builder(model, path, &scene);
  Eigen::Matrix4d root = Eigen::Matrix4d::Identity();
  root.topLeftCorner<3, 3>() *= options.scale;
  std::vector<int> roots;
  const int scene_index = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (scene_index < static_cast<int>(model.scenes.size())) {
    roots = model.scenes[scene_index].nodes;
  } else {
    std::vector<bool> child(model.nodes.size(), false);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && c < static_cast<int>(child.size())) child[c] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!child[i]) roots.push_back(static_cast<int>(i));
  }
  for (int r : roots)
    builder.AddNode(r, root, 0);
  if (builder.skipped_primitives() > 0)
    scene.warnings.push_back(path.string() + ": skipped " +
                             std::to_string(builder.skipped_primitives()) +
                             " line/point primitive(s); only triangles are rendered");
  if (builder.ragged_primitives() > 0)
    scene.warnings.push_back(path.string() + ": " + std::to_string(builder.ragged_primitives()) +
                             " triangle primitive(s) have an index count that is not a multiple "
                             "of 3; the trailing indices are ignored");
  if (scene.triangles.empty()) ThrowFileError(path, "the scene has no triangles");
  if (scene.materials.empty()) scene.materials.push_back(Material{});
  scene.Check();
  return scene;
}

}  // namespace codedvo::scenes
