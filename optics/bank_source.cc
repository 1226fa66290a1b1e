#include "optics/bank_source.h"

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/image_io.h"
#include "optics/psf.h"
#include "optics/psf_bank_io.h"
#include "optics/psf_resample.h"
#include "optics/zernike.h"

namespace codedvo::optics {
namespace {

PupilMap ResolveHeightMap(const BankSource& source, const OpticsOptions& options) {
  if (!source.height_map.empty()) return ReadHeightMap(source.height_map, options.pupil_samples);
  const std::vector<double> coefficients = ReadZernikeCoefficients(source.zernike);
  PupilMap map;
  if (source.zernike_basis == ZernikeBasisKind::kNoll) {
    map = HeightMapFromNoll(coefficients, options.pupil_samples, options.pupil_extent);
  } else {
    const ZernikeBasis basis = ReadZernikeBasis(source.zernike_basis_file, options.pupil_samples);
    map = HeightMapFromPhaseCam3D(coefficients, basis, options.reference_wavelength_m);
  }
  map.provenance["file"] = source.zernike;
  return map;
}

// The bank as the file holds it or as the mask gives it, at the bank's own pitch.
PsfBank LoadOrComputeBank(const BankSource& source, const OpticsOptions& options) {
  if (source.bank.empty()) {
    const MaskMaps maps = ResolveMask(source, options);
    return ComputePsfBank(maps.height_m, maps.aperture, options);
  }
  PsfBank bank = ReadPsfBank(source.bank, options.DepthsM());
  if (LowerExtension(source.bank) == ".npy") {
    // CodedVO's .npy stores only values: its depths and wavelengths are the options'.
    bank.wavelengths_m = options.wavelengths_m;
    bank.parameters["optics"] = options.ToJson();
  }
  return bank;
}

}  // namespace

bool BankSource::HasMask() const {
  return !height_map.empty() || !zernike.empty();
}

void BankSource::Check(bool allow_bank) const {
  const std::string p = "bank source: ";
  Ensure(std::isfinite(pixel_pitch_ratio) && pixel_pitch_ratio >= 1.0,
         p + "pixel_pitch_ratio must be a number >= 1 (the sensor's pixels over the bank's)");
  if (!bank.empty()) {
    Ensure(allow_bank, p + "a bank file is not accepted here; give height_map or zernike");
    Ensure(!HasMask() && aperture.empty(),
           p + "give either bank or a phase mask (height_map, zernike, aperture), not both");
    return;
  }
  Ensure(HasMask(), p + (allow_bank ? "no PSF bank: give bank, height_map or zernike"
                                    : "no phase mask: give height_map or zernike"));
  Ensure(height_map.empty() || zernike.empty(), p + "give either height_map or zernike, not both");
  if (zernike.empty()) return;
  if (zernike_basis == ZernikeBasisKind::kNoll) {
    Ensure(zernike_basis_file.empty(),
           p + "zernike_basis_file needs zernike_basis phasecam3d (noll polynomials are computed)");
  } else {
    Ensure(!zernike_basis_file.empty(),
           p + "zernike_basis phasecam3d needs zernike_basis_file (e.g. zernike_basis_u2.txt)");
  }
}

nlohmann::json BankSource::ToJson() const {
  nlohmann::json json = nlohmann::json::object();
  auto put = [&](const char* key, const std::string& value) {
    if (!value.empty()) json[key] = value;
  };
  put("bank", bank);
  put("height_map", height_map);
  put("zernike", zernike);
  if (!zernike.empty()) json["zernike_basis"] = EnumName(kZernikeBasisNames, zernike_basis);
  put("zernike_basis_file", zernike_basis_file);
  put("aperture", aperture);
  if (pixel_pitch_ratio != 1.0) json["pixel_pitch_ratio"] = pixel_pitch_ratio;
  return json;
}

MaskMaps ResolveMask(const BankSource& source, const OpticsOptions& options) {
  source.Check(/*allow_bank=*/false);
  MaskMaps maps;
  maps.height_m = ResolveHeightMap(source, options);
  maps.aperture = source.aperture.empty()
                      ? CircularAperture(options.pupil_samples, options.pupil_extent)
                      : ReadAperture(source.aperture, options.pupil_samples);
  return maps;
}

PsfBank ResolveBank(const BankSource& source, const OpticsOptions& options) {
  source.Check(/*allow_bank=*/true);
  return ResamplePsfBank(LoadOrComputeBank(source, options), source.pixel_pitch_ratio);
}

PsfBank FisherGoldenBank(const std::string& reference_dir) {
  const OpticsOptions options;
  BankSource source;
  source.height_map = reference_dir + "/phasecam3d/FisherMask_HeightMap.txt";
  MaskMaps maps = ResolveMask(source, options);
  maps.height_m.provenance["file"] = "FisherMask_HeightMap.txt";
  return ComputePsfBank(maps.height_m, maps.aperture, options);
}

}  // namespace codedvo::optics
