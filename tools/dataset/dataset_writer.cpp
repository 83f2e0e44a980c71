#include "tools/dataset/dataset_writer.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

namespace parallax::tools {

std::string write_data_yaml(const std::string& dir) {
  std::error_code ec;
  for (const char* split : {"train", "val", "test"}) {
    std::filesystem::create_directories(dir + "/images/" + split, ec);
    std::filesystem::create_directories(dir + "/labels/" + split, ec);
  }
  if (ec) return "cannot create '" + dir + "': " + ec.message();
  std::ofstream f(dir + "/data.yaml");
  f << "# Parallax detector dataset (tools/parallax gen-dataset), Ultralytics YOLO layout\n"
    << "path: " << std::filesystem::absolute(dir).string() << "\n"
    << "train: images/train\nval: images/val\ntest: images/test\n"
    << "names:\n  0: person\n  1: box\n  2: pillar\n";
  return f ? "" : "cannot write " + dir + "/data.yaml";
}

std::string yolo_labels(const sim::RenderTarget& frame, const LabelPolicy& policy) {
  std::string out;
  char line[96];
  const double w = frame.width_px;
  const double h = frame.height_px;
  for (const auto& o : frame.obstacles) {
    if (o.visible_fraction < policy.min_visible_fraction) continue;
    if (o.box.width_px() < policy.min_box_px || o.box.height_px() < policy.min_box_px) continue;
    // Pixel boxes are inclusive pixel-centre bounds; the label box spans the pixel edges.
    const double x0 = o.box.x_min;
    const double x1 = o.box.x_max + 1.0;
    const double y0 = o.box.y_min;
    const double y1 = o.box.y_max + 1.0;
    std::snprintf(line, sizeof(line), "%d %.6f %.6f %.6f %.6f\n", static_cast<int>(o.kind),
                  0.5 * (x0 + x1) / w, 0.5 * (y0 + y1) / h, (x1 - x0) / w, (y1 - y0) / h);
    out += line;
  }
  return out;
}

std::string write_sample(const std::string& dir, const std::string& split, const std::string& stem,
                         const sim::RenderTarget& frame, const LabelPolicy& policy) {
  const cv::Mat img(frame.height_px, frame.width_px, CV_8UC1,
                    const_cast<std::uint8_t*>(frame.left.data()));
  const std::string png = dir + "/images/" + split + "/" + stem + ".png";
  if (!cv::imwrite(png, img)) return "cannot write " + png;
  std::ofstream f(dir + "/labels/" + split + "/" + stem + ".txt");
  f << yolo_labels(frame, policy);
  return f ? "" : "cannot write the labels of " + stem;
}

}  // namespace parallax::tools
