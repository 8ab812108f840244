// Accuracy of a result.json against a truth.json (evaluation.h): 2D/3D errors, PCK, the report.
#include "vmocap/eval/evaluation.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vmocap/core/error.h"

namespace vmocap {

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
                    const std::string& result_name) {
  std::map<int, const MotionFrame*> result_by_frame;
  for (const MotionFrame& f : result.frames) result_by_frame[f.frame] = &f;
  Evaluation ev;
  std::vector<double> all, visible, all3d;
  std::array<double, kNumLandmarks> sum{};
  std::array<int, kNumLandmarks> count{};
  int within5 = 0, within10 = 0;
  for (const MotionFrame& t : truth.frames) {
    const auto it = result_by_frame.find(t.frame);
    if (it == result_by_frame.end()) continue;
    const MotionFrame& r = *it->second;
    double min_y = std::numeric_limits<double>::infinity(), max_y = -min_y;
    for (const Eigen::Vector2d& p : t.joints) {
      min_y = std::min(min_y, p.y());
      max_y = std::max(max_y, p.y());
    }
    const double height_px = std::max(max_y - min_y, 1.0);
    double frame_sum = 0;
    int frame_count = 0;
    for (int l = 0; l < kNumLandmarks; ++l) {
      if (excluded[l]) continue;
      const double e = (r.joints[l] - t.joints[l]).norm();
      all.push_back(e);
      if (!t.visible || (*t.visible)[l]) visible.push_back(e);
      within5 += e <= 0.05 * height_px;
      within10 += e <= 0.10 * height_px;
      sum[l] += e;
      ++count[l];
      frame_sum += e;
      ++frame_count;
      if (r.joints3d && t.joints3d) all3d.push_back(((*r.joints3d)[l] - (*t.joints3d)[l]).norm());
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
    ev.frames.push_back(t.frame);
    ev.frame_mean_px.push_back(frame_count ? frame_sum / frame_count : 0.0);
    ++ev.frames_compared;
  }
  if (ev.frames_compared == 0) {
    throw InputError(result_name,
                     "frames",
                     "no frame in common with the truth file (compare the frame indices)");
  }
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

namespace {
std::string StatsLine(const ErrorStats& s, const char* unit, double scale) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << "mean " << s.mean * scale << " " << unit
      << ", median " << s.median * scale << ", p95 " << s.p95 * scale << ", max " << s.max * scale
      << " (" << s.count << " landmark positions)";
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
  if (ev.error3d_m) out << "3D error: " << StatsLine(*ev.error3d_m, "mm", 1000) << "\n";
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
  if (ev.error3d_m) j["error3d_m"] = StatsJson(*ev.error3d_m);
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
