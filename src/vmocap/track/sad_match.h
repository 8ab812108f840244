// Template matching by the sum of absolute differences (METHOD.md section 3.1, equation 4), with
// the sequential similarity detection algorithm (SSDA): a candidate's sum stops accumulating as
// soon as it exceeds the best complete sum found so far, and candidates are visited nearest the
// predicted position first so that the bound is tight early.
//
// Images are 8-bit single-channel cv::Mat (CV_8UC1). A candidate (a, b) places the template's
// top-left pixel at column a, row b of the search image; a in [0, search.cols - N], b in [0,
// search.rows - N].
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace vmocap {

// How the integer minimum of the SAD surface is refined to sub-pixel precision, per axis, from the
// SAD at the minimum and its two neighbours.
enum class SubpixelFit {
  kParabola,    // vertex of the parabola through the three values (default: best on smooth video
                // texture)
  kEquiangular  // apex of the symmetric V through them (better for sharp, uncorrelated texture)
};

// The best match of a template in a search image.
struct SadMatch {
  int a = 0, b = 0;    // best candidate: template top-left at column a, row b of the search image
  uint32_t sad = 0;    // R(a, b), summed over all N x N pixels (0..255 per pixel)
  uint32_t score = 0;  // what was minimised: sad plus the motion penalty (= sad without one)
  Eigen::Vector2d refined{0,
                          0};  // sub-pixel (a, b); equals (a, b) on a border of the candidate range
  int64_t pixels_compared =
      0;  // absolute differences computed (work measure; N * N per full candidate)
};

// The template pixels that take part in a match: in template row r, the columns [begin[r], end[r])
// (a convex mask, such as the outline of a hand, has one such span per row; an empty row has
// begin == end). Masking keeps the background that moves behind a small part out of its sums.
struct TemplateSpans {
  std::vector<int> begin, end;  // one entry per template row
  // Returns spans covering every pixel of a cols x rows template.
  static TemplateSpans Full(int cols, int rows);
  // Returns the number of pixels covered.
  int Pixels() const;
};

// Returns the SAD of the template placed with its top-left at (a, b) of `search_gray`.
uint32_t SadAt(const cv::Mat& search_gray, const cv::Mat& template_gray, int a, int b);
// The same over the masked pixels `spans` only.
uint32_t SadAt(const cv::Mat& search_gray,
               const cv::Mat& template_gray,
               const TemplateSpans& spans,
               int a,
               int b);

// Returns the exact minimum of R(a, b) over every candidate, computing every sum in full (the
// reference). Ties go to the first candidate in raster order (smallest b, then smallest a).
SadMatch ExhaustiveSad(const cv::Mat& search_gray,
                       const cv::Mat& template_gray,
                       SubpixelFit fit = SubpixelFit::kParabola);
// The same over the masked pixels `spans` only (pixels_compared counts masked pixels), minimising
// R(a, b) + round(penalty_per_px2 * |(a, b) - predicted_ab|^2): a motion prior that keeps the
// match on the predicted one of two look-alike parts (a swinging foot passing the other foot).
SadMatch ExhaustiveSad(const cv::Mat& search_gray,
                       const cv::Mat& template_gray,
                       const TemplateSpans& spans,
                       const Eigen::Vector2i& predicted_ab,
                       double penalty_per_px2,
                       SubpixelFit fit = SubpixelFit::kParabola);

// Returns the same minimum as ExhaustiveSad (same candidate, same tie rule) by SSDA: candidates in
// square rings of growing radius around `predicted_ab` (clamped to the candidate range), each sum
// abandoned once it exceeds the best complete sum (checked after every template row).
SadMatch SsdaMatch(const cv::Mat& search_gray,
                   const cv::Mat& template_gray,
                   const Eigen::Vector2i& predicted_ab,
                   SubpixelFit fit = SubpixelFit::kParabola);
// The same over the masked pixels `spans` only, with the motion penalty of the masked
// ExhaustiveSad (whose best it returns); rings whose penalty alone exceeds the best score are not
// visited.
SadMatch SsdaMatch(const cv::Mat& search_gray,
                   const cv::Mat& template_gray,
                   const TemplateSpans& spans,
                   const Eigen::Vector2i& predicted_ab,
                   double penalty_per_px2 = 0,
                   SubpixelFit fit = SubpixelFit::kParabola);

}  // namespace vmocap
