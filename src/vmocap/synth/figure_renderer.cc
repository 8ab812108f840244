#include "vmocap/synth/figure_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

using Color = Eigen::Vector3d;  // BGR, 0..255

std::uint32_t Hash(std::int64_t x, std::int64_t y, std::int64_t z, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
  h ^= static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
  h ^= seed * 0x27D4EB2F165667C5ull;
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  return static_cast<std::uint32_t>(h);
}

// Smooth value noise in 0..1 with unit lattice spacing.
double ValueNoise(const Eigen::Vector3d& p, std::uint32_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy),
             iz = static_cast<std::int64_t>(fz);
  auto smooth = [](double t) { return t * t * (3 - 2 * t); };
  const double u = smooth(p.x() - fx), v = smooth(p.y() - fy), w = smooth(p.z() - fz);
  auto value = [&](int dx, int dy, int dz) {
    return Hash(ix + dx, iy + dy, iz + dz, seed) * (1.0 / 4294967296.0);
  };
  const double x00 = value(0, 0, 0) + u * (value(1, 0, 0) - value(0, 0, 0));
  const double x10 = value(0, 1, 0) + u * (value(1, 1, 0) - value(0, 1, 0));
  const double x01 = value(0, 0, 1) + u * (value(1, 0, 1) - value(0, 0, 1));
  const double x11 = value(0, 1, 1) + u * (value(1, 1, 1) - value(0, 1, 1));
  const double y0 = x00 + v * (x10 - x00), y1 = x01 + v * (x11 - x01);
  return y0 + w * (y1 - y0);
}

// Multi-octave value noise in 0..1 whose coarsest wavelength is `wavelength_m`.
double Fbm(const Eigen::Vector3d& p, double wavelength_m, int octaves, std::uint32_t seed) {
  double sum = 0, amplitude = 1, total = 0, frequency = 1.0 / wavelength_m;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * ValueNoise(p * frequency, seed + 101 * o);
    total += amplitude;
    amplitude *= 0.55;
    frequency *= 2.0;
  }
  return sum / total;
}

Color Mix(const Color& a, const Color& b, double t) {
  return a + (b - a) * std::clamp(t, 0.0, 1.0);
}

double SmoothStep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Striped shirt: two-colour bands around the part, wavy, over woven noise.
Color Shirt(const Eigen::Vector3d& p, std::uint32_t seed) {
  const double n = Fbm(p, 0.06, 3, seed);
  const double band = 0.5 + 0.5 * std::sin(2 * 3.14159265358979 * p.y() / 0.05 + 4.0 * (n - 0.5));
  const Color navy(140, 70, 35), sand(110, 175, 215);
  const double weave = Fbm(p, 0.025, 1, seed + 7);
  return Mix(navy, sand, SmoothStep(0.15, 0.85, band)) * (0.75 + 0.35 * n + 0.15 * weave);
}

Color Trousers(const Eigen::Vector3d& p, std::uint32_t seed) {
  const double n = Fbm(p, 0.05, 3, seed);
  const double patch = Fbm(p, 0.15, 2, seed + 3);
  return Mix(Color(95, 60, 40), Color(150, 115, 85), patch) * (0.65 + 0.6 * n);
}

Color Shoe(const Eigen::Vector3d& p, std::uint32_t seed) {
  return Color(40, 45, 60) * (0.7 + 0.7 * Fbm(p, 0.02, 3, seed));
}

Color Skin(const Eigen::Vector3d& p, std::uint32_t seed) {
  return Color(120, 150, 205) * (0.85 + 0.25 * Fbm(p, 0.025, 3, seed));
}

// Head in its own frame (origin at the neck end, crown at -y, face towards -z): skin, hair on the
// top and back, dark eyes and a mouth (features that template matching can lock on to).
Color Head(const Eigen::Vector3d& p, const BodyModel& model, std::uint32_t seed) {
  const double length = model.dimensions().head;
  const double half_width = model.dimensions().radius_start[Index(Part::kHead)].x();
  const double up = -p.y() / length;  // 0 at the chin, 1 at the crown
  const bool front = p.z() < 0;
  if (up > 0.68 || (p.z() > 0.25 * half_width && up > 0.3) || (!front && up > 0.45)) {
    return Color(25, 35, 55) * (0.6 + 0.9 * Fbm(p, 0.012, 3, seed + 11));
  }
  Color skin = Skin(p, seed);
  if (front) {
    for (double side : {-1.0, 1.0}) {
      const double ex = (p.x() - side * 0.38 * half_width) / (0.17 * half_width);
      const double ey = (up - 0.55) / 0.045;
      if (ex * ex + ey * ey < 1) return Color(45, 35, 35);
      const double bx = (p.x() - side * 0.38 * half_width) / (0.25 * half_width),
                   by = (up - 0.63) / 0.02;
      if (bx * bx + by * by < 1) return Color(30, 40, 60);
    }
    if (std::abs(p.x()) < 0.3 * half_width && std::abs(up - 0.25) < 0.025)
      return Color(80, 75, 150);
  }
  return skin;
}

Color Albedo(const BodyModel& model, Part part, const Eigen::Vector3d& p_part) {
  // Different noise per part, so that limbs do not carry copies of one pattern.
  const auto seed = static_cast<std::uint32_t>(1000 + 37 * Index(part));
  switch (part) {
    case Part::kWaist:
    case Part::kChest:
    case Part::kLUpperArm:
    case Part::kLForearm:
    case Part::kRUpperArm:
    case Part::kRForearm:
      return Shirt(p_part, seed);
    case Part::kLThigh:
    case Part::kLShin:
    case Part::kRThigh:
    case Part::kRShin:
      return Trousers(p_part, seed);
    case Part::kLFoot:
    case Part::kRFoot:
      return Shoe(p_part, seed);
    case Part::kHead:
      return Head(p_part, model, seed);
    case Part::kNeck:
    case Part::kLHand:
    case Part::kRHand:
      return Skin(p_part, seed);
  }
  return Color(128, 128, 128);
}

// Plaster wall: large blotches, medium mottling, fine grain; (a, b) in metres on the wall.
Color Wall(double a, double b) {
  const Eigen::Vector3d p(a, b, 0.37);
  const double blotch = Fbm(p, 0.6, 2, 5), mottle = Fbm(p, 0.12, 3, 6), grain = Fbm(p, 0.02, 2, 7);
  const Color base = Mix(Color(150, 175, 175), Color(110, 140, 160), blotch);
  return base * (0.7 + 0.35 * mottle + 0.2 * grain);
}

// Tiled floor: 0.5 m tiles in two tones with dark joints and noise; (a, b) in metres on the floor.
Color Floor(double a, double b) {
  const double tile = 0.5;
  const double ta = std::floor(a / tile), tb = std::floor(b / tile);
  const double ua = a / tile - ta, ub = b / tile - tb;
  const bool joint = ua < 0.03 || ub < 0.03;
  const Eigen::Vector3d p(a, b, 1.9);
  const double n = Fbm(p, 0.08, 3, 9);
  if (joint) return Color(60, 60, 65) * (0.8 + 0.4 * n);
  const bool dark = (static_cast<std::int64_t>(ta) + static_cast<std::int64_t>(tb)) % 2 != 0;
  return (dark ? Color(95, 110, 125) : Color(150, 160, 165)) * (0.75 + 0.45 * n);
}

}  // namespace

FigureRenderer::FigureRenderer(const PinholeCamera& camera, const AppearanceOptions& options)
    : camera_(camera), options_(options) {
  VMOCAP_CHECK(camera.IsValid()) << "camera " << camera.width << "x" << camera.height;
  VMOCAP_CHECK(options.supersampling >= 1 && options.supersampling <= 4) << options.supersampling;
  VMOCAP_CHECK(options.ambient >= 0 && options.ambient <= 1) << options.ambient;
  VMOCAP_CHECK(std::abs(options.light_direction_camera.norm() - 1) < 1e-6)
      << "light direction not unit";
  VMOCAP_CHECK(options.wall_depth_m > 0) << options.wall_depth_m;
  // Supersampled pixel (s x + (s - 1) / 2) is the centre of the block that averages into pixel x.
  const int s = options.supersampling;
  fine_camera_ = camera;
  fine_camera_.fx = camera.fx * s;
  fine_camera_.fy = camera.fy * s;
  fine_camera_.cx = (camera.cx + 0.5) * s - 0.5;
  fine_camera_.cy = (camera.cy + 0.5) * s - 0.5;
  fine_camera_.width = camera.width * s;
  fine_camera_.height = camera.height * s;

  fine_background_.create(fine_camera_.height, fine_camera_.width, CV_32FC3);
  for (int y = 0; y < fine_camera_.height; ++y) {
    cv::Vec3f* row = fine_background_.ptr<cv::Vec3f>(y);
    for (int x = 0; x < fine_camera_.width; ++x) {
      const Eigen::Vector3d ray = fine_camera_.Unproject(Eigen::Vector2d(x, y), 1.0);
      const Eigen::Vector3d on_wall = ray * options.wall_depth_m;
      Color c = Wall(on_wall.x(), -on_wall.y());
      if (options.camera_from_scene) {
        const Eigen::Isometry3d& camera_from_scene = *options.camera_from_scene;
        const Eigen::Vector3d floor_normal = camera_from_scene.linear().col(1);
        const Eigen::Vector3d floor_point = camera_from_scene.translation();
        const double denominator = floor_normal.dot(ray);
        const double t = denominator != 0 ? floor_normal.dot(floor_point) / denominator : -1;
        if (t > 0 && t < options.wall_depth_m) {
          const Eigen::Vector3d p_scene = camera_from_scene.inverse() * (t * ray);
          c = Floor(p_scene.x(), p_scene.z());
        }
      }
      row[x] =
          cv::Vec3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
    }
  }
}

void FigureRenderer::Render(const BodyModel& model, const BodyPose& pose_camera, cv::Mat* bgr) {
  ForwardKinematics(model, pose_camera, &kinematics_);
  rasterizer_.Render(model, kinematics_, fine_camera_, &raster_);
  fine_background_.copyTo(fine_frame_);
  const cv::Rect box = raster_.bounds;
  const Eigen::Vector3d& light = options_.light_direction_camera;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const std::int8_t* part_row = raster_.part.ptr<std::int8_t>(y);
    const cv::Vec3f* surface_row = raster_.surface.ptr<cv::Vec3f>(y);
    const cv::Vec3f* normal_row = raster_.normal.ptr<cv::Vec3f>(y);
    cv::Vec3f* out = fine_frame_.ptr<cv::Vec3f>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (part_row[x] < 0) continue;
      const Part part = PartAt(part_row[x]);
      const Eigen::Vector3d p_camera(surface_row[x][0], surface_row[x][1], surface_row[x][2]);
      const Eigen::Vector3d normal(normal_row[x][0], normal_row[x][1], normal_row[x][2]);
      const Color albedo =
          Albedo(model, part, Rasterizer::PointInPart(kinematics_, part, p_camera));
      const double shade =
          options_.ambient + (1 - options_.ambient) * std::max(0.0, normal.dot(light));
      const Color c = albedo * shade;
      out[x] =
          cv::Vec3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
    }
  }
  if (options_.supersampling == 1) {
    fine_frame_.convertTo(*bgr, CV_8UC3);
  } else {
    cv::resize(
        fine_frame_, frame_float_, cv::Size(camera_.width, camera_.height), 0, 0, cv::INTER_AREA);
    frame_float_.convertTo(*bgr, CV_8UC3);
  }
}

cv::Mat RenderFrame(const BodyModel& model,
                    const BodyPose& pose_camera,
                    const PinholeCamera& camera,
                    const AppearanceOptions& options) {
  FigureRenderer renderer(camera, options);
  cv::Mat bgr;
  renderer.Render(model, pose_camera, &bgr);
  return bgr;
}

}  // namespace vmocap
