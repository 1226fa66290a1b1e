#include "evaluator/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/image_io.h"
#include "core/limits.h"

namespace codedvo {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Distinct line colours (BGR), after matplotlib's tab10.
cv::Scalar SeriesColour(size_t i) {
  static constexpr int kTab10[][3] = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  const auto& c = kTab10[i % 10];
  return cv::Scalar(c[0], c[1], c[2]);
}

std::string FormatNumber(double v, int digits = 3) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, v);
  return buffer;
}

// "Nice" tick positions (1, 2, 5 x 10^k steps) covering [lo, hi].
std::vector<double> Ticks(double lo, double hi, int target = 6) {
  const double span = std::max(hi - lo, 1e-12);
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + step * 1e-9; t += step)
    ticks.push_back(std::fabs(t) < step * 1e-9 ? 0.0 : t);
  return ticks;
}

// A rectangle of the canvas mapped to data coordinates [x0, x1] x [y0, y1] (y up).
struct Axes {
  cv::Rect box;
  double x0, x1, y0, y1;
  cv::Point Map(double x, double y) const {
    const double u = box.x + (x - x0) / (x1 - x0) * box.width;
    const double v = box.y + box.height - (y - y0) / (y1 - y0) * box.height;
    return cv::Point(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
  }
};

void DrawText(cv::Mat& canvas, const std::string& text, cv::Point at, double scale,
              const cv::Scalar& colour = kBlack, bool centred = false) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  if (centred) at.x -= size.width / 2;
  cv::putText(canvas, text, at, kFont, scale, colour, 1, cv::LINE_AA);
}

void DrawAxes(cv::Mat& canvas, const Axes& axes, const std::string& x_label,
              const std::string& y_label) {
  for (double t : Ticks(axes.x0, axes.x1)) {
    const cv::Point p = axes.Map(t, axes.y0);
    cv::line(canvas, {p.x, axes.box.y}, {p.x, axes.box.y + axes.box.height}, kGrey, 1);
    DrawText(canvas, FormatNumber(t), {p.x, p.y + 18}, 0.45, kBlack, true);
  }
  for (double t : Ticks(axes.y0, axes.y1)) {
    const cv::Point p = axes.Map(axes.x0, t);
    cv::line(canvas, {axes.box.x, p.y}, {axes.box.x + axes.box.width, p.y}, kGrey, 1);
    DrawText(canvas, FormatNumber(t), {p.x - 48, p.y + 5}, 0.45);
  }
  cv::rectangle(canvas, axes.box, kBlack, 1);
  DrawText(canvas, x_label, {axes.box.x + axes.box.width / 2, axes.box.y + axes.box.height + 40},
           0.55, kBlack, true);
  DrawText(canvas, y_label, {axes.box.x - 55, axes.box.y - 10}, 0.55);
}

void DrawPolyline(cv::Mat& canvas, const Axes& axes, const std::vector<cv::Point2d>& points,
                  const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> pixels;
  for (const cv::Point2d& p : points)
    pixels.push_back(axes.Map(p.x, p.y));
  if (pixels.size() == 1) cv::circle(canvas, pixels[0], 3, colour, cv::FILLED);
  cv::polylines(canvas, pixels, false, colour, thickness, cv::LINE_AA);
}

void DrawLegend(cv::Mat& canvas, cv::Point at, const std::vector<std::string>& labels,
                const std::vector<cv::Scalar>& colours) {
  for (size_t i = 0; i < labels.size(); ++i) {
    const int y = at.y + static_cast<int>(i) * 22;
    cv::line(canvas, {at.x, y - 5}, {at.x + 28, y - 5}, colours[i], 3, cv::LINE_AA);
    DrawText(canvas, labels[i], {at.x + 36, y}, 0.5);
  }
}

void WriteCanvas(const std::filesystem::path& png, const cv::Mat& canvas) {
  Image image(canvas.cols, canvas.rows, 3);
  for (int y = 0; y < canvas.rows; ++y) {
    for (int x = 0; x < canvas.cols; ++x) {
      const cv::Vec3b bgr = canvas.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c)
        image.At(x, y, c) = bgr[2 - c] / 255.0f;
    }
  }
  WriteImage(png, image);
}

// Expands [lo, hi] by a margin, and to a minimum span so a still camera still gets axes.
void Pad(double* lo, double* hi, double fraction) {
  const double span = std::max(*hi - *lo, 1e-3);
  const double mid = 0.5 * (*lo + *hi);
  *lo = mid - 0.5 * span * (1 + 2 * fraction);
  *hi = mid + 0.5 * span * (1 + 2 * fraction);
}

}  // namespace

void TrajectoryPlotOptions::Check() const {
  Ensure(width_px >= 400 && width_px <= 8000,
         "trajectory plot options: width_px must be in 400..8000, got " + std::to_string(width_px));
  Ensure(
      height_px >= 300 && height_px <= 8000,
      "trajectory plot options: height_px must be in 300..8000, got " + std::to_string(height_px));
}

OptionTable<TrajectoryPlotOptions> TrajectoryPlotOptions::Table() {
  using O = TrajectoryPlotOptions;
  OptionTable<O> t;
  t.Add("width_px", &O::width_px, "Figure width, pixels", {"width"});
  t.Add("height_px", &O::height_px, "Figure height, pixels", {"height"});
  t.Add("title", &O::title, "Title prefix (the ATE of each estimate follows)");
  return t;
}

void WriteTrajectoryPlot(const std::filesystem::path& png, const Eigen::Matrix3Xd& gt_positions_m,
                         const std::vector<TrajectoryPlotSeries>& series,
                         const TrajectoryPlotOptions& options) {
  options.Check();
  Ensure(!series.empty() || gt_positions_m.cols() > 0, png.string() + ": nothing to plot");
  cv::Mat canvas(options.height_px, options.width_px, CV_8UC3, kWhite);
  // Title with every estimate's ATE.
  std::string title = options.title.empty() ? "Trajectory" : options.title;
  title += "  |  ATE RMSE:";
  for (const auto& s : series)
    title += " " + s.label + " " + FormatNumber(s.ate_rmse_m, 4) + " m";
  DrawText(canvas, title, {20, 30}, 0.6);

  // Left panel: top view, x to the right and z up, equal scale on both axes.
  const int half = options.width_px / 2;
  const cv::Rect left(80, 70, half - 120, options.height_px - 140);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, z0 = x0, z1 = -x0;
  auto extend = [&](const Eigen::Matrix3Xd& p) {
    for (int i = 0; i < p.cols(); ++i) {
      x0 = std::min(x0, p(0, i));
      x1 = std::max(x1, p(0, i));
      z0 = std::min(z0, p(2, i));
      z1 = std::max(z1, p(2, i));
    }
  };
  extend(gt_positions_m);
  for (const auto& s : series)
    extend(s.positions_m);
  Pad(&x0, &x1, 0.05);
  Pad(&z0, &z1, 0.05);
  // Equal aspect: widen the tighter axis.
  const double mpp = std::max((x1 - x0) / left.width, (z1 - z0) / left.height);
  const double xm = 0.5 * (x0 + x1), zm = 0.5 * (z0 + z1);
  Axes top{left, xm - 0.5 * mpp * left.width, xm + 0.5 * mpp * left.width,
           zm - 0.5 * mpp * left.height, zm + 0.5 * mpp * left.height};
  DrawAxes(canvas, top, "x [m]", "z [m]");
  DrawText(canvas, "top view (x-z)", {left.x + left.width / 2, left.y - 10}, 0.55, kBlack, true);
  auto xz = [](const Eigen::Matrix3Xd& p) {
    std::vector<cv::Point2d> points;
    for (int i = 0; i < p.cols(); ++i)
      points.emplace_back(p(0, i), p(2, i));
    return points;
  };
  std::vector<std::string> labels;
  std::vector<cv::Scalar> colours;
  if (gt_positions_m.cols() > 0) {
    DrawPolyline(canvas, top, xz(gt_positions_m), kBlack, 2);
    labels.push_back("ground truth");
    colours.push_back(kBlack);
  }
  for (size_t i = 0; i < series.size(); ++i) {
    DrawPolyline(canvas, top, xz(series[i].positions_m), SeriesColour(i), 2);
    labels.push_back(series[i].label + " (ATE " + FormatNumber(series[i].ate_rmse_m, 4) + " m)");
    colours.push_back(SeriesColour(i));
  }
  DrawLegend(canvas, {left.x + 10, left.y + 20}, labels, colours);

  // Right panel: ATE along time.
  const cv::Rect right(half + 80, 70, options.width_px - half - 120, options.height_px - 140);
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0, e1 = 0;
  for (const auto& s : series) {
    for (size_t i = 0; i < s.timestamps_s.size(); ++i) {
      t0 = std::min(t0, s.timestamps_s[i]);
      t1 = std::max(t1, s.timestamps_s[i]);
      e1 = std::max(e1, s.ate_m[i]);
    }
  }
  if (!std::isfinite(t0)) t0 = 0, t1 = 1;
  const double start = t0;
  double te0 = 0, te1 = t1 - start;
  Pad(&te0, &te1, 0.02);
  Axes ate{right, te0, te1, 0.0, std::max(e1, 1e-6) * 1.1};
  DrawAxes(canvas, ate, "time since start [s]", "ATE [m]");
  DrawText(canvas, "ATE along time", {right.x + right.width / 2, right.y - 10}, 0.55, kBlack, true);
  for (size_t i = 0; i < series.size(); ++i) {
    std::vector<cv::Point2d> points;
    for (size_t k = 0; k < series[i].timestamps_s.size(); ++k)
      points.emplace_back(series[i].timestamps_s[k] - start, series[i].ate_m[k]);
    DrawPolyline(canvas, ate, points, SeriesColour(i), 2);
  }
  WriteCanvas(png, canvas);
}

OptionTable<DepthGridOptions> DepthGridOptions::Table() {
  using O = DepthGridOptions;
  OptionTable<O> t;
  t.Add("tile_width_px", &O::tile_width_px, "Cell width, pixels", {"tile-width"});
  t.Add("min_depth_m", &O::min_depth_m, "Colour map near end, metres", {"min-depth"});
  t.Add("max_depth_m", &O::max_depth_m, "Colour map far end, metres", {"max-depth"});
  return t;
}

void DepthGridOptions::Check() const {
  Ensure(tile_width_px >= 32 && tile_width_px <= 2048,
         "depth grid options: tile_width_px must be in 32..2048, got " +
             std::to_string(tile_width_px));
  Ensure(std::isfinite(min_depth_m) && std::isfinite(max_depth_m) && max_depth_m > min_depth_m &&
             min_depth_m >= 0,
         "depth grid options: need 0 <= min_depth_m < max_depth_m, got " + NumberText(min_depth_m) +
             " and " + NumberText(max_depth_m));
}

namespace {

cv::Mat ColourTile(const Image& image, cv::Size size) {
  cv::Mat tile(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        const float v = image.At(x, y, image.channels >= 3 ? c : 0);
        tile.at<cv::Vec3b>(y, x)[2 - c] = static_cast<uchar>(
            std::lround(std::clamp(std::isfinite(v) ? v : 0.0f, 0.0f, 1.0f) * 255));
      }
    }
  }
  cv::Mat out;
  cv::resize(tile, out, size, 0, 0, cv::INTER_AREA);
  return out;
}

// Depth to the colour map: near (min) bright, far (max) dark; invalid black.
cv::Mat DepthTile(const Image& depth, cv::Size size, const DepthGridOptions& o) {
  cv::Mat value(depth.height, depth.width, CV_8UC1), valid(depth.height, depth.width, CV_8UC1);
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      const float d = depth.At(x, y);
      const bool ok = std::isfinite(d) && d > 0;
      const double u =
          ok ? std::clamp((d - o.min_depth_m) / (o.max_depth_m - o.min_depth_m), 0.0, 1.0) : 0;
      value.at<uchar>(y, x) = static_cast<uchar>(std::lround((1.0 - u) * 255));
      valid.at<uchar>(y, x) = ok ? 255 : 0;
    }
  }
  cv::Mat coloured;
  cv::applyColorMap(value, coloured, cv::COLORMAP_MAGMA);
  coloured.setTo(kBlack, valid == 0);
  cv::Mat out;
  cv::resize(coloured, out, size, 0, 0, cv::INTER_NEAREST);
  return out;
}

}  // namespace

namespace {

void DrawDepthGrid(const std::filesystem::path& png, const std::vector<DepthGridColumn>& columns,
                   const DepthGridOptions& options) {
  options.Check();
  Ensure(!columns.empty() && !columns[0].rows.empty(), png.string() + ": depth grid is empty");
  const size_t rows = columns[0].rows.size();
  for (const auto& c : columns) {
    Ensure(c.rows.size() == rows, png.string() + ": column '" + c.title + "' has " +
                                      std::to_string(c.rows.size()) + " rows, expected " +
                                      std::to_string(rows));
    for (const Image& image : c.rows) {
      Ensure(!image.Empty(), png.string() + ": column '" + c.title + "' has an empty image");
      Ensure(!c.is_depth || image.channels == 1,
             png.string() + ": depth column '" + c.title + "' must have one channel");
    }
  }
  const Image& first = columns[0].rows[0];
  const int tw = options.tile_width_px;
  const int th =
      std::max(1, static_cast<int>(std::lround(double(tw) * first.height / first.width)));
  const int gap = 4, header = 36, bar_w = 110;
  const int64_t width64 = static_cast<int64_t>(columns.size()) * (tw + gap) + gap + bar_w;
  const int64_t height64 = header + static_cast<int64_t>(rows) * (th + gap) + gap;
  CheckImageSize(png, "the depth grid", width64, height64, 3);  // Before OpenCV allocates.
  const int width = static_cast<int>(width64), height = static_cast<int>(height64);
  cv::Mat canvas(height, width, CV_8UC3, kWhite);
  for (size_t c = 0; c < columns.size(); ++c) {
    const int x = gap + static_cast<int>(c) * (tw + gap);
    DrawText(canvas, columns[c].title, {x + tw / 2, header - 12}, 0.6, kBlack, true);
    for (size_t r = 0; r < rows; ++r) {
      const int y = header + static_cast<int>(r) * (th + gap);
      const Image& image = columns[c].rows[r];
      const cv::Mat tile =
          columns[c].is_depth ? DepthTile(image, {tw, th}, options) : ColourTile(image, {tw, th});
      tile.copyTo(canvas(cv::Rect(x, y, tw, th)));
    }
  }
  // Colour bar: near (top, bright) to far (bottom, dark), labelled in metres.
  const int bx = width - bar_w + 10, by = header, bh = height - header - gap, bw = 24;
  cv::Mat ramp(bh, 1, CV_8UC1);
  for (int y = 0; y < bh; ++y)
    ramp.at<uchar>(y, 0) =
        static_cast<uchar>(std::lround(255.0 * (1.0 - double(y) / std::max(1, bh - 1))));
  cv::Mat ramp_colour;
  cv::applyColorMap(ramp, ramp_colour, cv::COLORMAP_MAGMA);
  cv::resize(ramp_colour, ramp_colour, {bw, bh}, 0, 0, cv::INTER_NEAREST);
  ramp_colour.copyTo(canvas(cv::Rect(bx, by, bw, bh)));
  cv::rectangle(canvas, cv::Rect(bx, by, bw, bh), kBlack, 1);
  for (double t : Ticks(options.min_depth_m, options.max_depth_m, 6)) {
    const int y =
        by + static_cast<int>(std::lround((t - options.min_depth_m) /
                                          (options.max_depth_m - options.min_depth_m) * (bh - 1)));
    cv::line(canvas, {bx + bw, y}, {bx + bw + 5, y}, kBlack, 1);
    DrawText(canvas, FormatNumber(t), {bx + bw + 8, y + 5}, 0.45);
  }
  DrawText(canvas, "depth [m]", {bx - 6, header - 12}, 0.5);
  WriteCanvas(png, canvas);
}

}  // namespace

void WriteDepthGrid(const std::filesystem::path& png, const std::vector<DepthGridColumn>& columns,
                    const DepthGridOptions& options) {
  try {
    DrawDepthGrid(png, columns, options);
  } catch (const cv::Exception& e) {
    ThrowFileError(png, "cannot draw the depth grid: " + OneLine(e.err));
  }
}

}  // namespace codedvo
