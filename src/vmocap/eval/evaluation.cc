// Accuracy of a result.json against a truth.json (evaluation.h): 2D/3D errors, PCK, the report.
#include "vmocap/eval/evaluation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// The roots of two frames' 3D joints, defined alike on both: the pelvis where both give it, else
// the midpoint of the hips where both give them, else nullopt.
std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> Roots3d(const MotionFrame& a,
                                                                   const MotionFrame& b) {
  const int pelvis = Index(Landmark::kPelvis), l = Index(Landmark::kLHip),
            r = Index(Landmark::kRHip);
  if (a.has_joint3d[pelvis] && b.has_joint3d[pelvis])
    return std::pair((*a.joints3d)[pelvis], (*b.joints3d)[pelvis]);
  if (a.has_joint3d[l] && a.has_joint3d[r] && b.has_joint3d[l] && b.has_joint3d[r]) {
    return std::pair(Eigen::Vector3d(0.5 * ((*a.joints3d)[l] + (*a.joints3d)[r])),
                     Eigen::Vector3d(0.5 * ((*b.joints3d)[l] + (*b.joints3d)[r])));
  }
  return std::nullopt;
}

// Adds the frame's root-aligned MPJPE and PA-MPJPE (metres) over the limb joints both give.
void AddAligned3d(const MotionFrame& r,
                  const MotionFrame& t,
                  const std::array<bool, kNumLandmarks>& excluded,
                  std::vector<double>* mpjpe,
                  std::vector<double>* pa_mpjpe) {
  std::vector<Landmark> joints;
  for (Landmark l : kLimbJoints) {
    if (!excluded[Index(l)] && r.has_joint3d[Index(l)] && t.has_joint3d[Index(l)])
      joints.push_back(l);
  }
  if (joints.size() < 4) return;
  const int n = static_cast<int>(joints.size());
  Eigen::Matrix3Xd from(3, n), to(3, n);
  for (int i = 0; i < n; ++i) {
    from.col(i) = (*r.joints3d)[Index(joints[i])];
    to.col(i) = (*t.joints3d)[Index(joints[i])];
  }
  if (const auto roots = Roots3d(r, t)) {
    const Eigen::Vector3d shift = roots->second - roots->first;
    mpjpe->push_back((to - (from.colwise() + shift)).colwise().norm().mean());
  }
  const Eigen::Matrix4d to_from = Eigen::umeyama(from, to, /*with_scaling=*/true);
  const Eigen::Matrix3Xd aligned =
      (to_from.topLeftCorner<3, 3>() * from).colwise() + to_from.topRightCorner<3, 1>();
  pa_mpjpe->push_back((to - aligned).colwise().norm().mean());
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

ErrorStats ComputeStats(std::vector<double> errors) {
  ErrorStats s;
  s.count = static_cast<int>(errors.size());
  if (errors.empty()) return s;
  std::sort(errors.begin(), errors.end());
  double sum = 0;
  for (double e : errors) sum += e;
  s.mean = sum / errors.size();
  const size_t n = errors.size();
  s.median = n % 2 ? errors[n / 2] : 0.5 * (errors[n / 2 - 1] + errors[n / 2]);
  s.p95 = errors[std::min(n - 1, static_cast<size_t>(std::ceil(0.95 * n)) - 1)];
  s.max = errors.back();
  return s;
}

Evaluation Evaluate(const MotionFile& result,
                    const MotionFile& truth,
                    const std::array<bool, kNumLandmarks>& excluded,
                    const std::string& result_name,
                    const std::vector<int>& skip_frames) {
  std::map<int, const MotionFrame*> result_by_frame;
  for (const MotionFrame& f : result.frames) result_by_frame[f.frame] = &f;
  const std::set<int> skip(skip_frames.begin(), skip_frames.end());
  Evaluation ev;
  std::vector<double> all, visible, all3d, mpjpe, pa_mpjpe, heights;
  std::array<double, kNumLandmarks> sum{};
  std::array<int, kNumLandmarks> count{};
  int within5 = 0, within10 = 0;
  for (const MotionFrame& t : truth.frames) {
    const auto it = result_by_frame.find(t.frame);
    if (it == result_by_frame.end() || skip.count(t.frame)) continue;
    const MotionFrame& r = *it->second;
    double min_y = std::numeric_limits<double>::infinity(), max_y = -min_y;
    for (int l = 0; l < kNumLandmarks; ++l) {
      if (!t.has_joint[l]) continue;
      min_y = std::min(min_y, t.joints[l].y());
      max_y = std::max(max_y, t.joints[l].y());
    }
    const double height_px = std::max(max_y - min_y, 1.0);
    heights.push_back(height_px);
    double frame_sum = 0;
    int frame_count = 0;
    for (int l = 0; l < kNumLandmarks; ++l) {
      if (excluded[l] || !t.has_joint[l] || !r.has_joint[l]) continue;
      const double e = (r.joints[l] - t.joints[l]).norm();
      all.push_back(e);
      if (!t.visible || (*t.visible)[l]) visible.push_back(e);
      within5 += e <= 0.05 * height_px;
      within10 += e <= 0.10 * height_px;
      sum[l] += e;
      ++count[l];
      frame_sum += e;
      ++frame_count;
      if (r.joints3d && t.joints3d && r.has_joint3d[l] && t.has_joint3d[l])
        all3d.push_back(((*r.joints3d)[l] - (*t.joints3d)[l]).norm());
      if (r.visible && t.visible) {
        if (!ev.visibility) ev.visibility.emplace();
        if ((*t.visible)[l]) {
          ++ev.visibility->truth_visible;
          ev.visibility->wrongly_hidden += !(*r.visible)[l];
        } else {
          ++ev.visibility->truth_hidden;
          ev.visibility->marked_hidden += !(*r.visible)[l];
        }
      }
    }
    if (r.joints3d && t.joints3d) AddAligned3d(r, t, excluded, &mpjpe, &pa_mpjpe);
    ev.frames.push_back(t.frame);
    ev.frame_mean_px.push_back(frame_count ? frame_sum / frame_count : 0.0);
    ++ev.frames_compared;
  }
  if (ev.frames_compared == 0) {
    throw InputError(result_name,
                     "frames",
                     skip.empty() ? "no frame in common with the truth file (compare the frame "
                                    "indices)"
                                  : "no frame in common with the truth file once the skipped "
                                    "frames are left out");
  }
  ev.body_height_px = Median(heights);
  if (!mpjpe.empty()) ev.mpjpe_root_m = ComputeStats(mpjpe);
  if (!pa_mpjpe.empty()) ev.pa_mpjpe_m = ComputeStats(pa_mpjpe);
  ev.error2d_px = ComputeStats(all);
  ev.error2d_visible_px = ComputeStats(visible);
  if (!all.empty()) {
    ev.pck5 = static_cast<double>(within5) / all.size();
    ev.pck10 = static_cast<double>(within10) / all.size();
  }
  for (int l = 0; l < kNumLandmarks; ++l) {
    ev.landmark_mean_px[l] =
        count[l] ? sum[l] / count[l] : std::numeric_limits<double>::quiet_NaN();
  }
  if (!all3d.empty()) ev.error3d_m = ComputeStats(all3d);
  return ev;
}

std::array<bool, kNumLandmarks> ParseLandmarkList(const std::string& list,
                                                  const std::string& option) {
  std::array<bool, kNumLandmarks> out{};
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty()) continue;
    if (const auto landmark = LandmarkFromName(name)) {
      out[Index(*landmark)] = true;
    } else if (const auto part = PartFromName(name); part && LandmarkAtPartEnd(*part)) {
      out[Index(*LandmarkAtPartEnd(*part))] = true;
    } else {
      throw InputError(
          option, name, "unknown landmark or part (expected e.g. r_wrist or r_forearm)");
    }
  }
  return out;
}

std::vector<int> ParseFrameList(const std::string& list, const std::string& option) {
  std::vector<int> frames;
  std::stringstream in(list);
  std::string item;
  const auto frame = [&](const std::string& text) {
    size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() || v < 0 || v > std::numeric_limits<int>::max()) {
      throw InputError(option,
                       text.substr(0, 40),
                       "expected a frame index (integer >= 0) or a range A:B, e.g. 0,45:50,99");
    }
    return static_cast<int>(v);
  };
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const size_t colon = item.find(':');
    if (colon == std::string::npos) {
      frames.push_back(frame(item));
      continue;
    }
    const int a = frame(item.substr(0, colon)), b = frame(item.substr(colon + 1));
    if (b < a) throw InputError(option, item.substr(0, 40), "expected a range A:B with A <= B");
    if (b - a > 10'000'000) throw InputError(option, item.substr(0, 40), "range too long");
    for (int f = a; f <= b; ++f) frames.push_back(f);
  }
  return frames;
}

namespace {
std::string StatsLine(const ErrorStats& s,
                      const char* unit,
                      double scale,
                      const char* counted = "landmark positions") {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << "mean " << s.mean * scale << " " << unit
      << ", median " << s.median * scale << ", p95 " << s.p95 * scale << ", max " << s.max * scale
      << " (" << s.count << " " << counted << ")";
  return out.str();
}
nlohmann::json StatsJson(const ErrorStats& s) {
  return {
      {"count", s.count}, {"mean", s.mean}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}
}  // namespace

std::string FormatEvaluation(const Evaluation& ev) {
  std::ostringstream out;
  out << "frames compared: " << ev.frames_compared << "\n";
  out << "2D error, all landmarks:     " << StatsLine(ev.error2d_px, "px", 1) << "\n";
  out << "2D error, visible landmarks: " << StatsLine(ev.error2d_visible_px, "px", 1) << "\n";
  out << std::fixed << std::setprecision(1) << "PCK@5% height: " << 100 * ev.pck5
      << " %   PCK@10% height: " << 100 * ev.pck10 << " %\n";
  if (ev.body_height_px > 0) {
    out << std::setprecision(1) << "body height: " << ev.body_height_px
        << " px (median extent of the truth's landmarks); mean 2D error " << std::setprecision(2)
        << 100 * ev.error2d_px.mean / ev.body_height_px << " % of it, visible landmarks "
        << 100 * ev.error2d_visible_px.mean / ev.body_height_px << " %\n"
        << std::setprecision(1);
  }
  if (ev.error3d_m) out << "3D error: " << StatsLine(*ev.error3d_m, "mm", 1000) << "\n";
  if (ev.mpjpe_root_m) {
    out << "MPJPE, root-aligned, 12 limb joints: "
        << StatsLine(*ev.mpjpe_root_m, "mm", 1000, "frames") << "\n";
  }
  if (ev.pa_mpjpe_m) {
    out << "PA-MPJPE, 12 limb joints:            "
        << StatsLine(*ev.pa_mpjpe_m, "mm", 1000, "frames") << "\n";
  }
  if (const auto& v = ev.visibility) {
    const auto percent = [](int part, int whole) { return whole ? 100.0 * part / whole : 0.0; };
    out << "hidden landmarks: the result marks " << v->marked_hidden << " of " << v->truth_hidden
        << " hidden positions hidden (" << percent(v->marked_hidden, v->truth_hidden) << " %), and "
        << v->wrongly_hidden << " of " << v->truth_visible << " visible ones ("
        << percent(v->wrongly_hidden, v->truth_visible) << " %)\n";
  }
  out << "per-landmark mean 2D error (px):\n";
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (std::isnan(ev.landmark_mean_px[l])) continue;
    out << "  " << std::left << std::setw(11) << LandmarkName(LandmarkAt(l)) << std::right
        << std::setw(8) << std::setprecision(2) << ev.landmark_mean_px[l] << "\n";
  }
  return out.str();
}

std::string EvaluationToJson(const Evaluation& ev) {
  nlohmann::json j;
  j["frames_compared"] = ev.frames_compared;
  j["error2d_px"] = StatsJson(ev.error2d_px);
  j["error2d_visible_px"] = StatsJson(ev.error2d_visible_px);
  j["pck5"] = ev.pck5;
  j["pck10"] = ev.pck10;
  j["body_height_px"] = ev.body_height_px;
  if (ev.error3d_m) j["error3d_m"] = StatsJson(*ev.error3d_m);
  if (ev.mpjpe_root_m) j["mpjpe_root_m"] = StatsJson(*ev.mpjpe_root_m);
  if (ev.pa_mpjpe_m) j["pa_mpjpe_m"] = StatsJson(*ev.pa_mpjpe_m);
  if (const auto& v = ev.visibility) {
    j["visibility"] = {{"truth_hidden", v->truth_hidden},
                       {"marked_hidden", v->marked_hidden},
                       {"truth_visible", v->truth_visible},
                       {"wrongly_hidden", v->wrongly_hidden}};
  }
  nlohmann::json per = nlohmann::json::object();
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (!std::isnan(ev.landmark_mean_px[l]))
      per[LandmarkName(LandmarkAt(l))] = ev.landmark_mean_px[l];
  }
  j["landmark_mean_px"] = per;
  nlohmann::json frames = nlohmann::json::array();
  for (size_t i = 0; i < ev.frames.size(); ++i)
    frames.push_back({ev.frames[i], ev.frame_mean_px[i]});
  j["frame_mean_px"] = frames;
  return j.dump(2) + "\n";
}

}  // namespace vmocap
