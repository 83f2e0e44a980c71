// Labelled detector data in the Ultralytics YOLO layout, so other tools can read it too:
//
//   DIR/data.yaml                 path, split folders and class names
//   DIR/images/{train,val,test}/NNNNNN.png     left camera, 8-bit grey
//   DIR/labels/{train,val,test}/NNNNNN.txt     one "class cx cy w h" line per object,
//                                              normalised to [0, 1] by the image size
//
// Classes: 0 person, 1 box, 2 pillar (ObstacleKind order). An obstacle is labelled when at
// least `min_visible_fraction` of it is visible and its box is at least `min_box_px` on
// both sides; smaller or mostly hidden ones are left out (neither positive nor ignored).
#pragma once

#include <cstdint>
#include <string>

#include "sim_hal/render/render_target.hpp"

namespace parallax::tools {

struct LabelPolicy {
  double min_visible_fraction = 0.25;
  int min_box_px = 4;
};

// Writes data.yaml; returns an error message, empty on success.
std::string write_data_yaml(const std::string& dir);

// Label lines for one frame (exposed for tests).
std::string yolo_labels(const sim::RenderTarget& frame, const LabelPolicy& policy);

// Writes images/<split>/<stem>.png and labels/<split>/<stem>.txt.
std::string write_sample(const std::string& dir, const std::string& split, const std::string& stem,
                         const sim::RenderTarget& frame, const LabelPolicy& policy);

}  // namespace parallax::tools
