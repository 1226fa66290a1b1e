// PSF bank files: multi-part EXR through OpenImageIO subimages, CodedVO's .npy, contact sheets.
#include "optics/psf_bank_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/exr_header.h"
#include "core/image.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "core/limits.h"
#include "core/oiio_exr_input.h"

namespace codedvo::optics {
namespace {

constexpr char kDepthAttribute[] = "codedvo:depth_m";
constexpr char kLayerAttribute[] = "codedvo:layer";
constexpr char kWavelengthsAttribute[] = "codedvo:wavelengths_m";
constexpr char kParametersAttribute[] = "codedvo:parameters";

std::string PartName(int layer) {
  char name[32];
  std::snprintf(name, sizeof(name), "depth_%02d", layer);
  return name;
}

// Layer d of bank as interleaved RGB floats.
std::vector<float> Layer(const PsfBank& bank, int d) {
  const size_t count = static_cast<size_t>(bank.kernel_size) * bank.kernel_size * 3;
  return std::vector<float>(bank.values.begin() + d * count, bank.values.begin() + (d + 1) * count);
}

void WriteExrParts(const std::filesystem::path& temp, const std::filesystem::path& target,
                   const PsfBank& bank) {
  const int k = bank.kernel_size;
  const std::string wavelengths = nlohmann::json(bank.wavelengths_m).dump();
  const std::string parameters = bank.parameters.dump();
  std::vector<OIIO::ImageSpec> specs;
  for (int d = 0; d < bank.DepthCount(); ++d) {
    OIIO::ImageSpec spec(k, k, 3, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B"};
    spec.alpha_channel = -1;
    spec.attribute("compression", "zip");
    // Without a DateTime OpenImageIO stamps the time of writing (capDate): the same bank must
    // give the same bytes (as core/image_io.cc does for every other EXR).
    spec.attribute("DateTime", "");
    spec.attribute("oiio:subimagename", PartName(d));
    const double depth_m = bank.depths_m[d];
    spec.attribute(kDepthAttribute, OIIO::TypeDesc::DOUBLE, &depth_m);
    spec.attribute(kLayerAttribute, d);
    spec.attribute(kWavelengthsAttribute, wavelengths);
    spec.attribute(kParametersAttribute, parameters);
    specs.push_back(spec);
  }
  auto output = OIIO::ImageOutput::create(temp.string());
  if (!output) ThrowFileError(target, "cannot write EXR: " + OneLine(OIIO::geterror()));
  if (!output->supports("multiimage")) ThrowFileError(target, "EXR writer lacks multi-part");
  if (!output->open(temp.string(), static_cast<int>(specs.size()), specs.data())) {
    ThrowFileError(target, "cannot write EXR: " + OneLine(output->geterror()));
  }
  for (int d = 0; d < bank.DepthCount(); ++d) {
    if (d > 0 && !output->open(temp.string(), specs[d], OIIO::ImageOutput::AppendSubimage)) {
      ThrowFileError(target,
                     "cannot write EXR part " + PartName(d) + ": " + OneLine(output->geterror()));
    }
    const std::vector<float> layer = Layer(bank, d);
    if (!output->write_image(OIIO::TypeDesc::FLOAT, layer.data())) {
      ThrowFileError(target,
                     "cannot write EXR part " + PartName(d) + ": " + OneLine(output->geterror()));
    }
  }
  if (!output->close()) ThrowFileError(target, "cannot write EXR: " + OneLine(output->geterror()));
}

double DepthOfPart(const OIIO::ImageSpec& spec, const std::filesystem::path& path, int part) {
  const OIIO::ParamValue* value = spec.find_attribute(kDepthAttribute);
  if (!value) {
    ThrowFileError(path, "EXR part " + std::to_string(part) + " has no " + kDepthAttribute +
                             " attribute (not a codedvo PSF bank?)");
  }
  if (value->type() == OIIO::TypeDesc::DOUBLE) return value->get<double>();
  if (value->type() == OIIO::TypeDesc::FLOAT) return value->get<float>();
  ThrowFileError(path, std::string("EXR attribute ") + kDepthAttribute + " is not a number");
}

void ReadBankMetadata(const OIIO::ImageSpec& spec, const std::filesystem::path& path,
                      PsfBank* bank) {
  const std::string where = path.string() + ": EXR attribute ";
  try {
    const std::string wavelengths = spec.get_string_attribute(kWavelengthsAttribute);
    if (!wavelengths.empty()) {
      bank->wavelengths_m =
          ParseJsonText(wavelengths, where + kWavelengthsAttribute).get<std::array<double, 3>>();
    }
    const std::string parameters = spec.get_string_attribute(kParametersAttribute);
    if (!parameters.empty())
      bank->parameters = ParseJsonText(parameters, where + kParametersAttribute);
  } catch (const nlohmann::json::exception& e) {
    ThrowFileError(path, std::string("bad PSF bank metadata: ") + e.what());
  }
}

// Appends part's R, G, B rows to *values, a band of rows at a time: memory grows with the rows
// the file really holds, so a truncated or lying file fails before a kernel_size^2 buffer is
// allocated for it.
void ReadPartRows(OIIO::ImageInput* input, int part, const std::filesystem::path& path,
                  std::vector<float>* values) {
  constexpr int kBandRows = 32;
  const OIIO::ImageSpec& spec = input->spec();
  const size_t row_values = static_cast<size_t>(spec.width) * 3;
  for (int y = 0; y < spec.height; y += kBandRows) {
    const int rows = std::min(kBandRows, spec.height - y);
    const size_t at = values->size();
    values->resize(at + rows * row_values);
    if (!input->read_scanlines(part, 0, spec.y + y, spec.y + y + rows, 0, 0, 3,
                               OIIO::TypeDesc::FLOAT, values->data() + at)) {
      ThrowFileError(
          path, "corrupt EXR part " + std::to_string(part) + ": " + OneLine(input->geterror()));
    }
  }
}

PsfBank ReadExrBank(const std::filesystem::path& path) {
  CheckExrHeader(path);
  const auto input = OpenExrInput(path);
  PsfBank bank;
  for (int part = 0; input->seek_subimage(part, 0); ++part) {
    const OIIO::ImageSpec& spec = input->spec();
    if (part >= kMaxDepthLayers)
      ThrowFileError(path, "EXR has more than the limit of " + std::to_string(kMaxDepthLayers) +
                               " parts (depth layers)");
    if (spec.width > kMaxFftSize)
      ThrowFileError(path, "EXR part " + std::to_string(part) + " is " +
                               std::to_string(spec.width) + " pixels wide, above the limit of " +
                               std::to_string(kMaxFftSize) + " for a PSF kernel");
    if (spec.width != spec.height || spec.width % 2 == 0) {
      ThrowFileError(path, "EXR part " + std::to_string(part) + " is " +
                               std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                               ": PSF kernels must be odd and square");
    }
    if (part == 0) {
      bank.kernel_size = spec.width;
      ReadBankMetadata(spec, path, &bank);
    } else if (spec.width != bank.kernel_size) {
      ThrowFileError(path, "EXR parts have different kernel sizes");
    }
    if (spec.nchannels != 3 || spec.channelnames != std::vector<std::string>{"R", "G", "B"}) {
      ThrowFileError(path, "EXR part " + std::to_string(part) + " has " +
                               std::to_string(spec.nchannels) +
                               " channels; a PSF bank needs exactly R, G, B");
    }
    bank.depths_m.push_back(DepthOfPart(spec, path, part));
    ReadPartRows(input.get(), part, path, &bank.values);
  }
  input->close();
  if (bank.depths_m.empty()) ThrowFileError(path, "EXR has no parts");
  bank.Check(path.string());
  return bank;
}

}  // namespace

void WritePsfBankExr(const std::filesystem::path& path, const PsfBank& bank) {
  bank.Check(path.string());
  WriteFileAtomically(path,
                      [&](const std::filesystem::path& temp) { WriteExrParts(temp, path, bank); });
}

void WritePsfBankNpy(const std::filesystem::path& path, const PsfBank& bank) {
  bank.Check(path.string());
  const size_t k = bank.kernel_size;
  WriteNpy(path, {bank.depths_m.size(), k, k, 3}, bank.values);
}

void WritePsfBank(const std::filesystem::path& path, const PsfBank& bank) {
  const std::string ext = LowerExtension(path);
  if (ext == ".exr") return WritePsfBankExr(path, bank);
  if (ext == ".npy") return WritePsfBankNpy(path, bank);
  ThrowFileError(path, "unsupported PSF bank extension '" + ext + "' (use .exr or .npy)");
}

PsfBank PsfBankFromArray(NpyArray array, const std::vector<double>& depths_m,
                         const std::filesystem::path& path) {
  const std::vector<size_t>& shape = array.shape;
  if (shape.size() != 4) {
    ThrowFileError(path, "PSF bank must be a rank-4 (D, K, K, 3) array, found rank " +
                             std::to_string(shape.size()));
  }
  if (shape[1] != shape[2] || shape[1] % 2 == 0) {
    ThrowFileError(path, "PSF kernels must be odd and square, found " + std::to_string(shape[1]) +
                             " x " + std::to_string(shape[2]));
  }
  if (shape[3] != 3) {
    ThrowFileError(path, "PSF bank needs 3 channels (R, G, B), found " + std::to_string(shape[3]));
  }
  if (shape[0] != depths_m.size()) {
    ThrowFileError(path, "PSF bank has " + std::to_string(shape[0]) +
                             " depth layers but the optics options give " +
                             std::to_string(depths_m.size()) +
                             " depths (set the depth samples to match)");
  }
  PsfBank bank;
  bank.depths_m = depths_m;
  bank.kernel_size = static_cast<int>(shape[1]);
  bank.values = std::move(array.values);
  bank.parameters = {{"source_file", path.string()}};
  bank.Check(path.string());
  return bank;
}

PsfBank ReadPsfBank(const std::filesystem::path& path,
                    const std::vector<double>& fallback_depths_m) {
  const std::string ext = LowerExtension(path);
  if (ext == ".exr") return ReadExrBank(path);
  if (ext == ".npy") {
    if (!std::filesystem::is_regular_file(path)) ThrowFileError(path, "file not found");
    return PsfBankFromArray(ReadNpy(path), fallback_depths_m, path);
  }
  ThrowFileError(path, "unsupported PSF bank extension '" + ext + "' (use .exr or .npy)");
}

void ContactSheetOptions::Check() const {
  Ensure(scale >= 1, "contact sheet scale must be >= 1");
  Ensure(gap >= 0, "contact sheet gap must be >= 0");
}

void WritePsfContactSheet(const std::filesystem::path& path, const PsfBank& bank,
                          const ContactSheetOptions& options) {
  options.Check();
  bank.Check(path.string());
  const int k = bank.kernel_size;
  const int tile = k * options.scale;
  const int pitch = tile + options.gap;
  Image sheet(options.gap + bank.DepthCount() * pitch, options.gap + 3 * pitch, 1, 0.5f);
  for (int d = 0; d < bank.DepthCount(); ++d) {
    for (int c = 0; c < 3; ++c) {
      float peak = 0;
      for (int r = 0; r < k; ++r) {
        for (int col = 0; col < k; ++col)
          peak = std::max(peak, bank.At(d, r, col, c));
      }
      const float scale = peak > 0 ? 1.0f / peak : 0.0f;
      const int x0 = options.gap + d * pitch;
      const int y0 = options.gap + c * pitch;
      for (int y = 0; y < tile; ++y) {
        for (int x = 0; x < tile; ++x) {
          sheet.At(x0 + x, y0 + y) =
              std::max(0.0f, bank.At(d, y / options.scale, x / options.scale, c) * scale);
        }
      }
    }
  }
  WriteImage(path, sheet);
}

}  // namespace codedvo::optics
