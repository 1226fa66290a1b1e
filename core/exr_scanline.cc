#include "core/exr_scanline.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfPartType.h>

#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/exr_float_reader.h"
#include "core/limits.h"

namespace codedvo {
namespace {

// Where each stored channel goes in the interleaved image, in OpenImageIO's order, or an empty
// list if the channel set is not one the fast path reads.
std::vector<int> ChannelSlots(const Imf::ChannelList& channels, Imf::PixelType* type) {
  std::vector<std::string> names;
  bool first = true;
  for (auto it = channels.begin(); it != channels.end(); ++it) {
    const Imf::Channel& c = it.channel();
    if (c.xSampling != 1 || c.ySampling != 1) return {};
    if (c.type != Imf::HALF && c.type != Imf::FLOAT) return {};
    if (!first && c.type != *type) return {};
    *type = c.type;
    first = false;
    names.push_back(it.name());
  }
  return ExrChannelSlots(names);  // OpenEXR lists channels alphabetically: A, B, G, R.
}

// Reads the data window's channels of type T into interleaved slots of *values.
template <typename T>
void ReadChannels(Imf::InputFile* file, const std::vector<int>& slots, Imf::PixelType type,
                  std::vector<T>* values) {
  const Imath::Box2i window = file->header().dataWindow();
  const size_t count = slots.size();
  Imf::FrameBuffer frame;
  size_t i = 0;
  for (auto it = file->header().channels().begin(); it != file->header().channels().end();
       ++it, ++i) {
    frame.insert(it.name(),
                 Imf::Slice::Make(type, values->data() + slots[i], window, count * sizeof(T), 0));
  }
  file->setFrameBuffer(frame);
  file->readPixels(window.min.y, window.max.y);
}

}  // namespace

bool ReadScanlineExr(const std::filesystem::path& path, Image* image, ImageFileInfo* info) {
  try {
    Imf::InputFile file(path.c_str(), 0);  // 0: decode on this thread.
    const Imf::Header& header = file.header();
    if (header.hasType() && header.type() != Imf::SCANLINEIMAGE) return false;
    if (header.hasTileDescription()) return false;
    Imf::PixelType type = Imf::FLOAT;
    const std::vector<int> slots = ChannelSlots(header.channels(), &type);
    if (slots.empty()) return false;
    const Imath::Box2i window = header.dataWindow();
    const int64_t width = int64_t{window.max.x} - window.min.x + 1;
    const int64_t height = int64_t{window.max.y} - window.min.y + 1;
    const int channels = static_cast<int>(slots.size());
    CheckImageSize(path, "the image", width, height, channels);
    *image = Image(static_cast<int>(width), static_cast<int>(height), channels);
    if (type == Imf::FLOAT) {
      ReadChannels(&file, slots, type, &image->pixels);
    } else {
      std::vector<Imath::half> halves(image->pixels.size());
      ReadChannels(&file, slots, type, &halves);
      for (size_t i = 0; i < halves.size(); ++i)
        image->pixels[i] = static_cast<float>(halves[i]);
    }
    if (info) {
      info->bits_per_channel = type == Imf::FLOAT ? 32 : 16;
      info->floating_point = true;
      info->channel_names = channels == 1
                                ? std::vector<std::string>{header.channels().begin().name()}
                                : std::vector<std::string>{"R", "G", "B", "A"};
      info->channel_names.resize(channels);
    }
    return true;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    ThrowFileError(path, "corrupt or truncated image: " + OneLine(e.what()));
  }
}

}  // namespace codedvo
