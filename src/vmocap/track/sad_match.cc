// SAD template matching: row sums, the exhaustive reference, and SSDA over nearest-first rings.
#include "vmocap/track/sad_match.h"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <vector>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// Fixed-width row pieces: with a constant trip count GCC's -O2 ("very cheap") vectoriser turns
// these into packed abs-diff-and-sum instructions (psadbw on x86), which it does not do for a loop
// of runtime length.
inline uint32_t Sad32(const uint8_t* s, const uint8_t* t) {
  uint32_t sum = 0;
  for (int i = 0; i < 32; ++i) sum += std::abs(int{s[i]} - int{t[i]});
  return sum;
}
inline uint32_t Sad16(const uint8_t* s, const uint8_t* t) {
  uint32_t sum = 0;
  for (int i = 0; i < 16; ++i) sum += std::abs(int{s[i]} - int{t[i]});
  return sum;
}
inline uint32_t Sad8(const uint8_t* s, const uint8_t* t) {
  uint32_t sum = 0;
  for (int i = 0; i < 8; ++i) sum += std::abs(int{s[i]} - int{t[i]});
  return sum;
}

// SAD of one template row of `n` pixels.
inline uint32_t RowSad(const uint8_t* s, const uint8_t* t, int n) {
  uint32_t sum = 0;
  int i = 0;
  for (; i + 32 <= n; i += 32) sum += Sad32(s + i, t + i);
  if (i + 16 <= n) {
    sum += Sad16(s + i, t + i);
    i += 16;
  }
  if (i + 8 <= n) {
    sum += Sad8(s + i, t + i);
    i += 8;
  }
  for (; i < n; ++i) sum += std::abs(int{s[i]} - int{t[i]});
  return sum;
}

// The search and template geometry shared by the matchers.
struct MatchGeometry {
  const uint8_t* search;
  size_t search_step;
  const uint8_t* templ;
  size_t template_step;
  int n_cols, n_rows;     // template size
  int max_a, max_b;       // candidate range [0, max_a] x [0, max_b]
  const int* span_begin;  // per template row: the masked columns [span_begin, span_end)
  const int* span_end;
  bool full;                       // every span is the whole row (the unmasked fast path)
  std::vector<int64_t> pixels_to;  // pixels_to[r]: masked pixels in rows 0..r-1
};

MatchGeometry Geometry(const cv::Mat& search_gray,
                       const cv::Mat& template_gray,
                       const TemplateSpans& spans) {
  VMOCAP_CHECK(search_gray.type() == CV_8UC1) << "search type " << search_gray.type();
  VMOCAP_CHECK(template_gray.type() == CV_8UC1) << "template type " << template_gray.type();
  VMOCAP_CHECK(!template_gray.empty() && template_gray.cols <= search_gray.cols &&
               template_gray.rows <= search_gray.rows)
      << "template " << template_gray.cols << "x" << template_gray.rows << ", search "
      << search_gray.cols << "x" << search_gray.rows;
  VMOCAP_CHECK(static_cast<int>(spans.begin.size()) == template_gray.rows &&
               spans.end.size() == spans.begin.size())
      << spans.begin.size() << " spans for " << template_gray.rows << " rows";
  for (int r = 0; r < template_gray.rows; ++r) {
    VMOCAP_CHECK(0 <= spans.begin[r] && spans.begin[r] <= spans.end[r] &&
                 spans.end[r] <= template_gray.cols)
        << "row " << r << " span " << spans.begin[r] << ".." << spans.end[r];
  }
  MatchGeometry g{search_gray.data,
                  search_gray.step[0],
                  template_gray.data,
                  template_gray.step[0],
                  template_gray.cols,
                  template_gray.rows,
                  search_gray.cols - template_gray.cols,
                  search_gray.rows - template_gray.rows,
                  spans.begin.data(),
                  spans.end.data(),
                  true,
                  std::vector<int64_t>(template_gray.rows + 1, 0)};
  for (int r = 0; r < template_gray.rows; ++r) {
    g.full = g.full && spans.begin[r] == 0 && spans.end[r] == template_gray.cols;
    g.pixels_to[r + 1] = g.pixels_to[r] + spans.end[r] - spans.begin[r];
  }
  return g;
}

// SAD of template row r placed on search row pointer `s` (the candidate's row r, column a).
inline uint32_t MaskedRowSad(const MatchGeometry& g, const uint8_t* s, int r) {
  if (g.full) return RowSad(s, g.templ + r * g.template_step, g.n_cols);
  const int begin = g.span_begin[r];
  return RowSad(s + begin, g.templ + r * g.template_step + begin, g.span_end[r] - begin);
}

inline uint32_t FullSad(const MatchGeometry& g, int a, int b) {
  const uint8_t* s = g.search + b * g.search_step + a;
  uint32_t sum = 0;
  for (int r = 0; r < g.n_rows; ++r) sum += MaskedRowSad(g, s + r * g.search_step, r);
  return sum;
}

// Returns the SAD at (a, b), or some partial sum > bound once the sum exceeds `bound`; adds the
// pixels compared to `*pixels_done`.
inline uint32_t BoundedSad(
    const MatchGeometry& g, int a, int b, uint32_t bound, int64_t* pixels_done) {
  const uint8_t* s = g.search + b * g.search_step + a;
  uint32_t sum = 0;
  int r = 0;
  while (r < g.n_rows) {
    sum += MaskedRowSad(g, s + r * g.search_step, r);
    ++r;
    if (sum > bound) break;
  }
  *pixels_done += g.pixels_to[r];
  return sum;
}

// Sub-pixel offset in [-0.5, 0.5] of the minimum from the SAD at -1, 0, +1.
double SubpixelOffset(double minus, double centre, double plus, SubpixelFit fit) {
  if (fit == SubpixelFit::kParabola) {
    const double curvature = minus - 2 * centre + plus;
    if (curvature <= 0) return 0;
    return std::clamp(0.5 * (minus - plus) / curvature, -0.5, 0.5);
  }
  const double rise = std::max(minus, plus) - centre;
  if (rise <= 0) return 0;
  return std::clamp(0.5 * (minus - plus) / rise, -0.5, 0.5);
}

// The motion penalty of candidate (a, b): round(weight * squared distance to the prediction).
struct MotionPenalty {
  int pa = 0, pb = 0;
  double weight = 0;
  uint32_t operator()(int a, int b) const {
    const double d2 = double(a - pa) * (a - pa) + double(b - pb) * (b - pb);
    return static_cast<uint32_t>(std::lround(weight * d2));
  }
};

MotionPenalty PenaltyAround(const Eigen::Vector2i& predicted_ab, double penalty_per_px2) {
  VMOCAP_CHECK(penalty_per_px2 >= 0) << penalty_per_px2;
  return {predicted_ab.x(), predicted_ab.y(), penalty_per_px2};
}

// Fills `match->refined` from the scores at the four neighbours of the minimum (a border axis stays
// integer).
void Refine(const MatchGeometry& g,
            SubpixelFit fit,
            const MotionPenalty& penalty,
            SadMatch* match) {
  const int a = match->a, b = match->b;
  const double centre = match->score;
  const auto score = [&](int x, int y) { return double(FullSad(g, x, y)) + penalty(x, y); };
  match->refined = Eigen::Vector2d(a, b);
  if (a > 0 && a < g.max_a) {
    match->refined.x() += SubpixelOffset(score(a - 1, b), centre, score(a + 1, b), fit);
  }
  if (b > 0 && b < g.max_b) {
    match->refined.y() += SubpixelOffset(score(a, b - 1), centre, score(a, b + 1), fit);
  }
}

}  // namespace

TemplateSpans TemplateSpans::Full(int cols, int rows) {
  TemplateSpans spans;
  spans.begin.assign(rows, 0);
  spans.end.assign(rows, cols);
  return spans;
}

int TemplateSpans::Pixels() const {
  int pixels = 0;
  for (size_t r = 0; r < begin.size(); ++r) pixels += end[r] - begin[r];
  return pixels;
}

uint32_t SadAt(const cv::Mat& search_gray, const cv::Mat& template_gray, int a, int b) {
  return SadAt(search_gray,
               template_gray,
               TemplateSpans::Full(template_gray.cols, template_gray.rows),
               a,
               b);
}

uint32_t SadAt(const cv::Mat& search_gray,
               const cv::Mat& template_gray,
               const TemplateSpans& spans,
               int a,
               int b) {
  const MatchGeometry g = Geometry(search_gray, template_gray, spans);
  VMOCAP_CHECK(a >= 0 && a <= g.max_a && b >= 0 && b <= g.max_b) << "(" << a << ", " << b << ")";
  return FullSad(g, a, b);
}

SadMatch ExhaustiveSad(const cv::Mat& search_gray, const cv::Mat& template_gray, SubpixelFit fit) {
  return ExhaustiveSad(search_gray,
                       template_gray,
                       TemplateSpans::Full(template_gray.cols, template_gray.rows),
                       {0, 0},
                       0.0,
                       fit);
}

SadMatch ExhaustiveSad(const cv::Mat& search_gray,
                       const cv::Mat& template_gray,
                       const TemplateSpans& spans,
                       const Eigen::Vector2i& predicted_ab,
                       double penalty_per_px2,
                       SubpixelFit fit) {
  const MatchGeometry g = Geometry(search_gray, template_gray, spans);
  const MotionPenalty penalty = PenaltyAround(predicted_ab, penalty_per_px2);
  SadMatch best;
  best.score = std::numeric_limits<uint32_t>::max();
  for (int b = 0; b <= g.max_b; ++b) {
    for (int a = 0; a <= g.max_a; ++a) {
      const uint32_t sad = FullSad(g, a, b);
      const uint32_t score = sad + penalty(a, b);
      if (score < best.score) {
        best.sad = sad;
        best.score = score;
        best.a = a;
        best.b = b;
      }
    }
  }
  best.pixels_compared = int64_t{g.max_a + 1} * (g.max_b + 1) * spans.Pixels();
  Refine(g, fit, penalty, &best);
  return best;
}

SadMatch SsdaMatch(const cv::Mat& search_gray,
                   const cv::Mat& template_gray,
                   const Eigen::Vector2i& predicted_ab,
                   SubpixelFit fit) {
  return SsdaMatch(search_gray,
                   template_gray,
                   TemplateSpans::Full(template_gray.cols, template_gray.rows),
                   predicted_ab,
                   0.0,
                   fit);
}

SadMatch SsdaMatch(const cv::Mat& search_gray,
                   const cv::Mat& template_gray,
                   const TemplateSpans& spans,
                   const Eigen::Vector2i& predicted_ab,
                   double penalty_per_px2,
                   SubpixelFit fit) {
  const MatchGeometry g = Geometry(search_gray, template_gray, spans);
  const MotionPenalty penalty = PenaltyAround(predicted_ab, penalty_per_px2);
  const int ca = std::clamp(predicted_ab.x(), 0, g.max_a);
  const int cb = std::clamp(predicted_ab.y(), 0, g.max_b);
  SadMatch best;
  best.a = ca;
  best.b = cb;
  best.sad = FullSad(g, ca, cb);
  best.score = best.sad + penalty(ca, cb);
  int64_t pixels_done = spans.Pixels();
  // Ties must resolve as in the raster-order reference: an equal score wins when it comes earlier
  // in raster order. Sums equal to the bound are completed (the test is "exceeds"), so ties are
  // always seen.
  const auto visit = [&](int a, int b) {
    const uint32_t pen = penalty(a, b);
    if (pen > best.score) return;
    const uint32_t sad = BoundedSad(g, a, b, best.score - pen, &pixels_done);
    const uint32_t score = sad + pen;
    if (score < best.score ||
        (score == best.score && (b < best.b || (b == best.b && a < best.a)))) {
      best.sad = sad;
      best.score = score;
      best.a = a;
      best.b = b;
    }
  };
  // Every candidate of ring r is at least r - offset from the prediction (Chebyshev, so also
  // Euclidean), offset being how far clamping moved the ring's centre.
  const int offset = std::max(std::abs(ca - predicted_ab.x()), std::abs(cb - predicted_ab.y()));
  const int max_radius = std::max(std::max(ca, g.max_a - ca), std::max(cb, g.max_b - cb));
  for (int r = 1; r <= max_radius; ++r) {
    const double nearest = std::max(0, r - offset);
    if (penalty_per_px2 > 0 &&
        std::lround(penalty_per_px2 * nearest * nearest) > static_cast<long>(best.score))
      break;
    const int a0 = std::max(ca - r, 0), a1 = std::min(ca + r, g.max_a);
    if (cb - r >= 0) {
      for (int a = a0; a <= a1; ++a) visit(a, cb - r);  // top side of the ring
    }
    if (cb + r <= g.max_b) {
      for (int a = a0; a <= a1; ++a) visit(a, cb + r);  // bottom side
    }
    const int b0 = std::max(cb - r + 1, 0), b1 = std::min(cb + r - 1, g.max_b);
    if (ca - r >= 0) {
      for (int b = b0; b <= b1; ++b) visit(ca - r, b);  // left side
    }
    if (ca + r <= g.max_a) {
      for (int b = b0; b <= b1; ++b) visit(ca + r, b);  // right side
    }
  }
  best.pixels_compared = pixels_done;
  Refine(g, fit, penalty, &best);
  return best;
}

}  // namespace vmocap
