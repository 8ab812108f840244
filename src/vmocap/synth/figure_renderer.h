// Renders the body model as a textured figure for synthetic clips: cloth-like procedural texture
// that moves rigidly with each part (a function of the surface point in the part's own frame),
// skin-coloured head and hands with some texture, a static textured background, mild Lambert
// shading and supersampled (anti-aliased) edges, so that the gradient method and template matching
// see camera-like images.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/render/rasterizer.h"

namespace vmocap {

// How the figure and its surroundings look.
struct AppearanceOptions {
  int supersampling = 2;  // rays per output pixel along each axis; 1 renders aliased edges
  double ambient = 0.4;   // brightness of surfaces facing away from the light, 0..1
  // Unit direction towards the light in the camera frame (default: above, in front, a little left).
  Eigen::Vector3d light_direction_camera = Eigen::Vector3d(-0.3, -0.65, -0.7).normalized();
  // Where the scene (y down, floor at y = 0) is: with it the background is a textured floor and a
  // wall; without it, a textured wall perpendicular to the optical axis.
  std::optional<Eigen::Isometry3d> camera_from_scene;
  double wall_depth_m = 9.0;  // camera z of the back wall, metres
};

// Renders frames of one camera; keeps the background and the rasteriser buffers between frames, so
// rendering a clip allocates nothing per frame.
class FigureRenderer {
 public:
  // Prepares the background for `camera` (its image size is the output size). Checks `options`.
  FigureRenderer(const PinholeCamera& camera, const AppearanceOptions& options = {});

  // Renders `model` in `pose_camera` (camera frame) into `bgr` (CV_8UC3, camera size).
  void Render(const BodyModel& model, const BodyPose& pose_camera, cv::Mat* bgr);

  const PinholeCamera& camera() const { return camera_; }

 private:
  PinholeCamera camera_, fine_camera_;  // output camera, supersampled camera
  AppearanceOptions options_;
  cv::Mat fine_background_;  // CV_32FC3, supersampled, BGR 0..255
  cv::Mat fine_frame_;       // CV_32FC3 work image
  cv::Mat frame_float_;      // CV_32FC3 at output size
  Rasterizer rasterizer_;
  PartRaster raster_;
  BodyKinematics kinematics_;
};

// Returns one rendered BGR frame (CV_8UC3, camera.width x camera.height) of `model` in
// `pose_camera` (camera frame), seen by `camera`. Deterministic: the same arguments give the same
// image. For many frames of one camera, FigureRenderer avoids rebuilding the background.
cv::Mat RenderFrame(const BodyModel& model,
                    const BodyPose& pose_camera,
                    const PinholeCamera& camera,
                    const AppearanceOptions& options = {});

}  // namespace vmocap
