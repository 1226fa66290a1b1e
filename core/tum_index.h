// TUM RGB-D index files (Sturm et al., IROS 2012; https://cvg.cit.tum.de/data/datasets/rgbd-dataset
// /file_formats): rgb.txt and depth.txt hold "timestamp path" lines, associations.txt (written by
// associate.py) "t1 path1 t2 path2" lines; '#' starts a comment. The one parser of these files:
// core/rgbd_frames.cc lists frames from it and the evaluator takes timestamps from it.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace codedvo {

// A TUM index file (rgb.txt, depth.txt): (timestamp in seconds, path relative to the dataset
// root) per line. Throws "file:line: ..." for a wrong field count or a non-number, and naming the
// file when it is missing or lists nothing.
std::vector<std::pair<double, std::string>> ReadTumIndex(const std::filesystem::path& path);

struct TumAssociationLine {
  double rgb_timestamp_s = 0.0;    // Seconds (ICL-NUIM: the frame index).
  std::string rgb;                 // Path relative to the dataset root.
  double depth_timestamp_s = 0.0;  // Seconds.
  std::string depth;               // Path relative to the dataset root.
  int line = 0;                    // 1-based line in the file, for messages.
  bool depth_first = false;        // The line lists depth first (ICL-NUIM's order).
};

// Whether an index path names a depth map: its first folder starts with "depth" (TUM's depth/,
// ICL-NUIM's depth/) or a later folder does.
bool IsTumDepthPath(const std::string& path);

// associations.txt, in file order. The depth column is recognised by IsTumDepthPath, so rgb-first
// (TUM associate.py rgb.txt depth.txt) and depth-first (ICL-NUIM) both work. Throws
// "file:line: ..." for a wrong field count, a non-number or paths that name neither order, and
// naming the file when it is missing or lists no frames.
std::vector<TumAssociationLine> ReadTumAssociations(const std::filesystem::path& path);

}  // namespace codedvo
