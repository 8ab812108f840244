#include "vmocap/track/sad_match.h"

#include <algorithm>
#include <cstdlib>
#include <limits>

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
  int n_cols, n_rows;  // template size
  int max_a, max_b;    // candidate range [0, max_a] x [0, max_b]
};

MatchGeometry Geometry(const cv::Mat& search_gray, const cv::Mat& template_gray) {
  VMOCAP_CHECK(search_gray.type() == CV_8UC1) << "search type " << search_gray.type();
  VMOCAP_CHECK(template_gray.type() == CV_8UC1) << "template type " << template_gray.type();
  VMOCAP_CHECK(!template_gray.empty() && template_gray.cols <= search_gray.cols &&
               template_gray.rows <= search_gray.rows)
      << "template " << template_gray.cols << "x" << template_gray.rows << ", search "
      << search_gray.cols << "x" << search_gray.rows;
  return {search_gray.data,
          search_gray.step[0],
          template_gray.data,
          template_gray.step[0],
          template_gray.cols,
          template_gray.rows,
          search_gray.cols - template_gray.cols,
          search_gray.rows - template_gray.rows};
}

inline uint32_t FullSad(const MatchGeometry& g, int a, int b) {
  const uint8_t* s = g.search + b * g.search_step + a;
  uint32_t sum = 0;
  for (int r = 0; r < g.n_rows; ++r) {
    sum += RowSad(s + r * g.search_step, g.templ + r * g.template_step, g.n_cols);
  }
  return sum;
}

// Returns the SAD at (a, b), or some partial sum > bound once the sum exceeds `bound`; adds the
// rows done to `*rows_done`.
inline uint32_t BoundedSad(
    const MatchGeometry& g, int a, int b, uint32_t bound, int64_t* rows_done) {
  const uint8_t* s = g.search + b * g.search_step + a;
  uint32_t sum = 0;
  int r = 0;
  while (r < g.n_rows) {
    sum += RowSad(s + r * g.search_step, g.templ + r * g.template_step, g.n_cols);
    ++r;
    if (sum > bound) break;
  }
  *rows_done += r;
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

// Fills `match->refined` from the SAD at the four neighbours of the minimum (a border axis stays
// integer).
void Refine(const MatchGeometry& g, SubpixelFit fit, SadMatch* match) {
  const int a = match->a, b = match->b;
  const double centre = match->sad;
  match->refined = Eigen::Vector2d(a, b);
  if (a > 0 && a < g.max_a) {
    match->refined.x() += SubpixelOffset(FullSad(g, a - 1, b), centre, FullSad(g, a + 1, b), fit);
  }
  if (b > 0 && b < g.max_b) {
    match->refined.y() += SubpixelOffset(FullSad(g, a, b - 1), centre, FullSad(g, a, b + 1), fit);
  }
}

}  // namespace

uint32_t SadAt(const cv::Mat& search_gray, const cv::Mat& template_gray, int a, int b) {
  const MatchGeometry g = Geometry(search_gray, template_gray);
  VMOCAP_CHECK(a >= 0 && a <= g.max_a && b >= 0 && b <= g.max_b) << "(" << a << ", " << b << ")";
  return FullSad(g, a, b);
}

SadMatch ExhaustiveSad(const cv::Mat& search_gray, const cv::Mat& template_gray, SubpixelFit fit) {
  const MatchGeometry g = Geometry(search_gray, template_gray);
  SadMatch best;
  best.sad = std::numeric_limits<uint32_t>::max();
  for (int b = 0; b <= g.max_b; ++b) {
    for (int a = 0; a <= g.max_a; ++a) {
      const uint32_t sad = FullSad(g, a, b);
      if (sad < best.sad) {
        best.sad = sad;
        best.a = a;
        best.b = b;
      }
    }
  }
  best.pixels_compared = int64_t{g.max_a + 1} * (g.max_b + 1) * g.n_cols * g.n_rows;
  Refine(g, fit, &best);
  return best;
}

SadMatch SsdaMatch(const cv::Mat& search_gray,
                   const cv::Mat& template_gray,
                   const Eigen::Vector2i& predicted_ab,
                   SubpixelFit fit) {
  const MatchGeometry g = Geometry(search_gray, template_gray);
  const int ca = std::clamp(predicted_ab.x(), 0, g.max_a);
  const int cb = std::clamp(predicted_ab.y(), 0, g.max_b);
  SadMatch best;
  best.a = ca;
  best.b = cb;
  best.sad = FullSad(g, ca, cb);
  int64_t rows_done = g.n_rows;
  // Ties must resolve as in the raster-order reference: an equal sum wins when it comes earlier in
  // raster order. Sums equal to the bound are completed (the test is "exceeds"), so ties are always
  // seen.
  const auto visit = [&](int a, int b) {
    const uint32_t sad = BoundedSad(g, a, b, best.sad, &rows_done);
    if (sad < best.sad || (sad == best.sad && (b < best.b || (b == best.b && a < best.a)))) {
      best.sad = sad;
      best.a = a;
      best.b = b;
    }
  };
  const int max_radius = std::max(std::max(ca, g.max_a - ca), std::max(cb, g.max_b - cb));
  for (int r = 1; r <= max_radius; ++r) {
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
  best.pixels_compared = rows_done * g.n_cols;
  Refine(g, fit, &best);
  return best;
}

}  // namespace vmocap
