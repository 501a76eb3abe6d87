#include "seil/sensors/neighbour_distances.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nanoflann.hpp>
#include <thread>

#include "seil/core/error.h"

namespace seil::sensors {
namespace {

struct TreeCloud {
  const std::vector<Eigen::Vector3f>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, TreeCloud>, TreeCloud, 3, std::uint32_t>;

// Runs work(part, begin, end) over [0, n) split into at most `threads` parts of at least
// `grain` items, the first part on the calling thread.
template <class Work>
void in_parallel(std::size_t n, int threads, std::size_t grain, const Work& work) {
  const std::size_t parts = std::max<std::size_t>(1, std::min<std::size_t>(std::max(threads, 1), n / grain + 1));
  std::vector<std::thread> pool;
  for (std::size_t p = 1; p < parts; ++p) pool.emplace_back(work, p, n * p / parts, n * (p + 1) / parts);
  work(0, 0, n / parts);
  for (std::thread& t : pool) t.join();
}

// The k + 1 smallest squared distances include the point itself (or a duplicate of it, also 0),
// so their root sum over k is the mean over its k nearest others.
float mean_of_smallest(const float* d2, std::size_t count) {
  double sum = 0.0;
  for (std::size_t j = 0; j < count; ++j) sum += std::sqrt(d2[j]);
  return static_cast<float>(sum / static_cast<double>(count - 1));
}

void check_neighbour_count(std::size_t n, int k) {
  if (k <= 0 || n <= static_cast<std::size_t>(k))
    throw Error("neighbour distances: " + std::to_string(k) + " neighbours among " + std::to_string(n) + " points");
}

// Points sorted into cubic cells of side h over the cloud's bounding box, coordinates stored by
// axis so that the distance loop vectorises.
struct Grid {
  float h = 0.0f;
  Eigen::Array3f lo;
  Eigen::Array3i dims;
  std::vector<std::uint32_t> start;  // cell c holds sorted points [start[c], start[c + 1])
  std::vector<float> x, y, z;
  std::vector<std::uint32_t> original;

  Eigen::Array3i cell_of(const Eigen::Vector3f& p) const {
    const Eigen::Array3f f = ((p.array() - lo) / h).floor();
    return f.cast<int>().max(0).min(dims - 1);
  }
  std::size_t index(const Eigen::Array3i& c) const {
    return (static_cast<std::size_t>(c.z()) * dims.y() + c.y()) * dims.x() + c.x();
  }
};

// The side at which an average point shares its cell with about `per_cell` others, for points
// on surfaces (cells fill as h^2): one counting pass at a first guess from the bounding box, then
// rescaled. At most `max_cells` cells, so that a volume of points cannot ask for a huge grid.
Grid build_grid(const std::vector<Eigen::Vector3f>& points, double per_cell) {
  const std::size_t n = points.size();
  Grid g;
  Eigen::Array3f lo = Eigen::Array3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (const Eigen::Vector3f& p : points) {
    lo = lo.min(p.array());
    hi = hi.max(p.array());
  }
  const Eigen::Array3f extent = (hi - lo).max(1e-6f);
  const double max_cells = std::max<double>(4.0 * n, 4096.0);
  const auto side_for_limit = [&](double h) {
    const double cells = std::ceil(extent.x() / h + 1) * std::ceil(extent.y() / h + 1) * std::ceil(extent.z() / h + 1);
    return cells <= max_cells ? h : h * std::cbrt(cells / max_cells) * 1.01;
  };
  Eigen::Array3f sorted_extent = extent;
  std::sort(sorted_extent.data(), sorted_extent.data() + 3);
  const double area = static_cast<double>(sorted_extent[1]) * sorted_extent[2];
  double h = side_for_limit(std::sqrt(per_cell * area / static_cast<double>(n)));
  g.lo = lo;
  std::vector<std::uint32_t> cell(n);
  for (int pass = 0; pass < 2; ++pass) {
    g.h = static_cast<float>(h);
    g.dims = ((extent / g.h).floor().cast<int>() + 1);
    g.start.assign(static_cast<std::size_t>(g.dims.prod()) + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      cell[i] = static_cast<std::uint32_t>(g.index(g.cell_of(points[i])));
      ++g.start[cell[i] + 1];
    }
    if (pass == 1) break;
    double shared = 0.0;  // the mean, over points, of the number of points in their cell
    for (std::size_t c = 1; c < g.start.size(); ++c) shared += static_cast<double>(g.start[c]) * g.start[c];
    shared /= static_cast<double>(n);
    if (shared > 0.5 * per_cell && shared < 2.0 * per_cell) break;
    h = side_for_limit(h * std::sqrt(per_cell / shared));
  }
  for (std::size_t c = 1; c < g.start.size(); ++c) g.start[c] += g.start[c - 1];
  g.x.resize(n);
  g.y.resize(n);
  g.z.resize(n);
  g.original.resize(n);
  std::vector<std::uint32_t> next(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t s = next[cell[i]]++;
    g.x[s] = points[i].x();
    g.y[s] = points[i].y();
    g.z[s] = points[i].z();
    g.original[s] = static_cast<std::uint32_t>(i);
  }
  return g;
}

// Squared distances from (px, py, pz) to count candidates; compiled for AVX-512 and AVX2 too, chosen at run
// time, since the default x86-64 target has 4-wide vectors only.
__attribute__((target_clones("avx512f", "avx2", "default"))) void squared_distances(const float* cx, const float* cy,
                                                                                    const float* cz, std::size_t count,
                                                                                    float px, float py, float pz,
                                                                                    float* d2) {
  for (std::size_t j = 0; j < count; ++j) {
    const float dx = cx[j] - px, dy = cy[j] - py, dz = cz[j] - pz;
    d2[j] = dx * dx + dy * dy + dz * dz;
  }
}

struct Smallest {
  float mean = 0.0f;     // the mean root of the wanted smallest values (over wanted - 1)
  float largest = 0.0f;  // the largest of them
};

// The candidates' squared distances are held in blocks of kLanes, the last block filled up with
// +infinity, so that the passes below are whole vectors (GCC's vector types: one AVX-512
// register, two AVX2 ones, four SSE ones, whichever clone the processor runs).
constexpr std::size_t kLanes = 16;
using Floats = float __attribute__((vector_size(4 * kLanes)));
using Ints = std::int32_t __attribute__((vector_size(4 * kLanes)));
using Doubles = double __attribute__((vector_size(8 * kLanes / 2)));
using HalfFloats = float __attribute__((vector_size(4 * kLanes / 2)));

std::size_t padded(std::size_t count) { return (count + kLanes - 1) / kLanes * kLanes; }

// A vector's lanes summed (or their largest) by halving it in registers, a few instructions where
// a loop over the lanes takes each one out alone. Inlined into each clone, so in its instructions.
using Ints8 = std::int32_t __attribute__((vector_size(32)));
using Ints4 = std::int32_t __attribute__((vector_size(16)));
using Doubles4 = double __attribute__((vector_size(32)));
using Doubles2 = double __attribute__((vector_size(16)));

__attribute__((always_inline)) inline std::int32_t sum_of_lanes(const Ints& v) {
  const Ints8 a = __builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7) +
                  __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15);
  const Ints4 c = __builtin_shufflevector(a, a, 0, 1, 2, 3) + __builtin_shufflevector(a, a, 4, 5, 6, 7);
  return c[0] + c[1] + c[2] + c[3];
}

__attribute__((always_inline)) inline std::int32_t largest_lane(const Ints& v) {
  const Ints8 a = __builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7);
  const Ints8 b = __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15);
  const Ints8 ab = ((a > b) & a) | ((a <= b) & b);
  const Ints4 c = __builtin_shufflevector(ab, ab, 0, 1, 2, 3);
  const Ints4 d = __builtin_shufflevector(ab, ab, 4, 5, 6, 7);
  const Ints4 cd = ((c > d) & c) | ((c <= d) & d);
  return std::max(std::max(cd[0], cd[1]), std::max(cd[2], cd[3]));
}

__attribute__((always_inline)) inline double sum_of_lanes(const Doubles& v) {
  const Doubles4 a = __builtin_shufflevector(v, v, 0, 1, 2, 3) + __builtin_shufflevector(v, v, 4, 5, 6, 7);
  const Doubles2 c = __builtin_shufflevector(a, a, 0, 1) + __builtin_shufflevector(a, a, 2, 3);
  return c[0] + c[1];
}

__attribute__((target_clones("avx512f", "avx2", "default"))) std::size_t count_at_most(const float* values,
                                                                                       std::size_t n, float x) {
  const Floats xs = x - Floats{};  // a splat: x - 0 is x for every x, so no instruction
  Ints at_most = {};
  for (std::size_t j = 0; j < n; j += kLanes) {
    Floats v;
    std::memcpy(&v, values + j, sizeof v);
    at_most -= v <= xs;  // a true comparison is -1
  }
  return static_cast<std::size_t>(sum_of_lanes(at_most));
}

// out = the values in (lo, hi], in order, then kLanes of +infinity; returns their number. `out`
// holds as many floats. One compress instruction per vector where the processor has AVX-512
// (compilers do not vectorise a compaction by themselves).
__attribute__((target("avx512f"))) std::size_t keep_within_avx512(const float* values, std::size_t n, float lo,
                                                                  float hi, float* out) {
  const __m512 los = _mm512_set1_ps(lo), his = _mm512_set1_ps(hi);
  const __m512 infinity = _mm512_set1_ps(std::numeric_limits<float>::infinity());
  std::size_t kept = 0;
  for (std::size_t j = 0; j < n; j += kLanes) {
    const __m512 v = _mm512_loadu_ps(values + j);
    const __mmask16 within = _mm512_cmp_ps_mask(v, his, _CMP_LE_OQ) & _mm512_cmp_ps_mask(v, los, _CMP_GT_OQ);
    _mm512_storeu_ps(out + kept, _mm512_mask_compress_ps(infinity, within, v));
    kept += static_cast<std::size_t>(__builtin_popcount(within));
  }
  return kept;
}

std::size_t keep_within(const float* values, std::size_t n, float lo, float hi, float* out) {
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  if (avx512) return keep_within_avx512(values, n, lo, hi, out);
  std::size_t kept = 0;
  for (std::size_t j = 0; j < n; ++j) {
    out[kept] = values[j];
    kept += (values[j] > lo) & (values[j] <= hi);
  }
  std::fill(out + kept, out + kept + kLanes, std::numeric_limits<float>::infinity());
  return kept;
}

// The largest finite value (0 if none): non-negative floats order as their bits do.
__attribute__((target_clones("avx512f", "avx2", "default"))) float largest_finite(const float* values, std::size_t n) {
  const Ints infinity_bits = Ints{} + 0x7f800000;
  Ints largest = {};
  for (std::size_t j = 0; j < n; j += kLanes) {
    Ints bits;
    std::memcpy(&bits, values + j, sizeof bits);
    bits &= bits < infinity_bits;
    const Ints larger = bits > largest;
    largest = (bits & larger) | (largest & ~larger);
  }
  const std::int32_t bits = largest_lane(largest);
  float out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}

// Of kLanes values (+infinity where there are fewer), the r-th smallest (from 0) and how many
// are below it: each value's count of smaller ones, and of ones at most its size, for all lanes
// at once; the value whose range of ranks holds r is the one. No branch on the data.
struct Ranked {
  float value = 0.0f;
  std::size_t below = 0;
};
__attribute__((target_clones("avx512f", "avx2", "default"))) Ranked ranked(const float* few, std::size_t r) {
  Floats f;
  std::memcpy(&f, few, sizeof f);
  Ints smaller = {}, at_most = {};
  for (std::size_t j = 0; j < kLanes; ++j) {  // all lanes, a fixed loop: +infinity counts nowhere
    const Floats fj = few[j] - Floats{};
    smaller -= fj < f;
    at_most -= fj <= f;
  }
  const Ints rs = Ints{} + static_cast<std::int32_t>(r);
  const Ints holds = (smaller <= rs) & (at_most > rs);
  // Every lane that holds r holds the same value and count. The value is positive, so its bits
  // order as an integer's.
  Ranked out;
  const std::int32_t bits = largest_lane(holds & (Ints)f);
  std::memcpy(&out.value, &bits, sizeof bits);
  out.below = static_cast<std::size_t>(largest_lane(holds & smaller));
  return out;
}

// One pass at two thresholds lo < hi: how many values are at most each, and the roots of those
// at most lo (the rest 0) into `roots`, to be summed by sum_of_roots.
struct TwoCounts {
  std::size_t at_most_lo = 0, at_most_hi = 0;
};
__attribute__((target_clones("avx512f", "avx2", "default"))) TwoCounts count_at_two(const float* values, std::size_t n,
                                                                                    float lo, float hi, float* roots) {
  std::uint32_t at_most_lo = 0, at_most_hi = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const float v = values[j];
    at_most_lo += v <= lo;
    at_most_hi += v <= hi;
    roots[j] = v <= lo ? std::sqrt(v) : 0.0f;
  }
  return {at_most_lo, at_most_hi};
}

// The sum of roots[0, n) (n a multiple of kLanes), in double.
__attribute__((target_clones("avx512f", "avx2", "default"))) double sum_of_roots(const float* roots, std::size_t n) {
  Doubles sum = {}, sum2 = {};  // two chains: an add's latency is several of its throughput
  for (std::size_t j = 0; j < n; j += kLanes) {
    HalfFloats r, r2;
    std::memcpy(&r, roots + j, sizeof r);
    std::memcpy(&r2, roots + j + kLanes / 2, sizeof r2);
    sum += __builtin_convertvector(r, Doubles);
    sum2 += __builtin_convertvector(r2, Doubles);
  }
  return sum_of_lanes(sum + sum2);
}

// The sum of the roots of the values below t, in double; `roots` holds n floats of scratch.
__attribute__((target_clones("avx512f", "avx2", "default"))) double sum_of_roots_below(const float* values,
                                                                                       std::size_t n, float t,
                                                                                       float* roots) {
  for (std::size_t j = 0; j < n; ++j) roots[j] = values[j] < t ? std::sqrt(values[j]) : 0.0f;
  return sum_of_roots(roots, n);
}

// The `wanted` smallest of values[0, count) (count >= wanted; padded as above). Counting passes
// narrow a bracket (lo, hi] around the wanted-th value, c(<= lo) < wanted <= c(<= hi), until it
// holds a few values, which are then ranked. The first pass counts at 0.9 and 1.1 times `guess`
// (a neighbouring point's wanted-th value: about the same), which most often is the bracket at
// once; the next ones interpolate, since squared distances to points on a surface are spread
// about evenly. A general selection (std::nth_element) spends most of its time on mispredicted
// branches at these sizes (a few hundred values); the passes here are free of data-dependent
// branches. `roots` holds padded(count) floats.
Smallest smallest_of(const float* values, std::size_t count, std::size_t wanted, float guess, float* roots) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr float kUnbounded = std::numeric_limits<float>::max();  // every value, not the padding
  constexpr std::size_t kFew = kLanes;
  const std::size_t n = padded(count);
  float lo = -1.0f, hi = kUnbounded, x;
  std::size_t c_lo = 0, c_hi = count;
  bool roots_to_lo = false;  // roots holds the roots of the values at most lo (the rest 0)
  if (guess > 0.0f && guess < kInf) {
    const float near_lo = 0.9f * guess, near_hi = 1.1f * guess;
    const TwoCounts near = count_at_two(values, n, near_lo, near_hi, roots);
    if (near.at_most_lo >= wanted) {
      hi = near_lo;
      c_hi = near.at_most_lo;
    } else if (near.at_most_hi >= wanted) {
      lo = near_lo;
      c_lo = near.at_most_lo;
      hi = near_hi;
      c_hi = near.at_most_hi;
      roots_to_lo = true;
    } else {
      lo = near_hi;
      c_lo = near.at_most_hi;
    }
  } else {
    hi = largest_finite(values, n);
  }
  const auto next_probe = [&] {
    if (hi == kUnbounded) return std::min(2.0f * lo, kUnbounded);
    // Interpolated, but at least an eighth of the bracket from either end, so that it shrinks.
    const float base = std::max(lo, 0.0f);
    const float share = (static_cast<float>(wanted - c_lo) - 0.5f) / static_cast<float>(c_hi - c_lo);
    return base + (hi - base) * std::clamp(share, 0.125f, 0.875f);
  };
  for (x = next_probe(); c_hi - c_lo > kFew && x > lo && x < hi; x = next_probe()) {
    const std::size_t at_most = count_at_most(values, n, x);
    if (at_most >= wanted) {
      hi = x;
      c_hi = at_most;
    } else {
      lo = x;
      c_lo = at_most;
      roots_to_lo = false;
    }
  }
  float t = hi;
  std::size_t below = c_lo;  // values below t
  double sum = 0.0;          // of the roots of the values below t
  if (c_hi - c_lo <= kFew) {
    float few[kFew + kLanes];
    (void)keep_within(values, n, lo, hi, few);
    const Ranked r = ranked(few, wanted - c_lo - 1);
    t = r.value;
    below = c_lo + r.below;
    if (roots_to_lo) {
      float few_roots[kFew];
      sum = sum_of_roots(roots, n) + sum_of_roots_below(few, kFew, t, few_roots);
    }
  } else {
    // Rare: a bracket that cannot be split further (one value repeated: duplicates of a point).
    std::vector<float> rest;
    for (std::size_t j = 0; j < n; ++j) {
      if (values[j] > lo && values[j] <= hi) rest.push_back(values[j]);
    }
    const auto nth = rest.begin() + static_cast<std::ptrdiff_t>(wanted - c_lo - 1);
    std::nth_element(rest.begin(), nth, rest.end());
    t = *nth;
    below = c_lo + static_cast<std::size_t>(std::count_if(rest.begin(), rest.end(), [t](float v) { return v < t; }));
    roots_to_lo = false;
  }
  if (!roots_to_lo) sum = sum_of_roots_below(values, n, t, roots);
  sum += static_cast<double>(wanted - below) * static_cast<double>(std::sqrt(t));
  return {static_cast<float>(sum / static_cast<double>(wanted - 1)), t};
}

// One query's scratch space, kept across queries.
struct Scratch {
  std::vector<float> cx, cy, cz, d2, roots;

  // d2 = the squared distances from p to the gathered candidates, padded (smallest_of).
  void distances_to(const Eigen::Array3f& p, std::size_t count) {
    d2.resize(padded(count));
    roots.resize(d2.size());
    squared_distances(cx.data(), cy.data(), cz.data(), count, p.x(), p.y(), p.z(), d2.data());
    std::fill(d2.begin() + static_cast<std::ptrdiff_t>(count), d2.end(), std::numeric_limits<float>::infinity());
  }

  void gather(const Grid& g, const Eigen::Array3i& lo, const Eigen::Array3i& hi) {
    cx.clear();
    cy.clear();
    cz.clear();
    for (int iz = lo.z(); iz <= hi.z(); ++iz) {
      for (int iy = lo.y(); iy <= hi.y(); ++iy) {
        const std::size_t row = g.index(Eigen::Array3i(lo.x(), iy, iz));
        const std::uint32_t b = g.start[row], e = g.start[row + hi.x() - lo.x() + 1];
        cx.insert(cx.end(), g.x.begin() + b, g.x.begin() + e);
        cy.insert(cy.end(), g.y.begin() + b, g.y.begin() + e);
        cz.insert(cz.end(), g.z.begin() + b, g.z.begin() + e);
      }
    }
  }
};

// How far from p no point outside the cells within `ring` of `cell` can lie: the distance to the
// nearest face of that block, where a face at the grid's edge has nothing beyond it.
float reach_of(const Grid& g, const Eigen::Array3i& cell, int ring, const Eigen::Array3f& p) {
  const Eigen::Array3f block_lo = g.lo + (cell - ring).cast<float>() * g.h;
  const Eigen::Array3f block_hi = g.lo + (cell + ring + 1).cast<float>() * g.h;
  float reach = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (cell[a] - ring > 0) reach = std::min(reach, p[a] - block_lo[a]);
    if (cell[a] + ring < g.dims[a] - 1) reach = std::min(reach, block_hi[a] - p[a]);
  }
  return reach - 1e-4f * g.h;  // the cells' own rounding
}

// A point whose neighbours reach beyond its cell's 3 x 3 x 3 block (sparse regions, flying
// pixels). `bound` is the k-th squared distance within that block, or infinity if the block held
// too few points: the true k-th neighbour lies no farther, so the ring of cells that reaches
// sqrt(bound) holds every neighbour, and one search there is exact. Without a bound, rings grow
// until their k-th neighbour lies within their reach.
float answer_alone(const Grid& g, const Eigen::Array3i& cell, const Eigen::Array3f& p, std::size_t wanted, float bound,
                   Scratch* s) {
  const int widest = g.dims.maxCoeff();
  int ring = 2;
  if (bound < std::numeric_limits<float>::infinity()) {
    const float beyond = std::sqrt(bound) - reach_of(g, cell, 1, p);
    ring = std::min(widest, std::max(2, 1 + static_cast<int>(std::ceil(beyond / g.h))));
  }
  for (;; ++ring) {
    s->gather(g, (cell - ring).max(0), (cell + ring).min(g.dims - 1));
    const std::size_t count = s->cx.size();
    if (count < wanted && ring < widest) continue;
    s->distances_to(p, count);
    const Smallest m = smallest_of(s->d2.data(), count, wanted, bound, s->roots.data());
    const float reach = reach_of(g, cell, ring, p);
    if (ring >= widest || (reach > 0.0f && m.largest <= reach * reach)) return m.mean;
  }
}

}  // namespace

std::vector<float> mean_neighbour_distances_by_tree(const std::vector<Eigen::Vector3f>& points, int k, int threads) {
  check_neighbour_count(points.size(), k);
  const TreeCloud cloud{points};
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  const std::size_t wanted = static_cast<std::size_t>(k) + 1;
  std::vector<float> mean(points.size());
  in_parallel(points.size(), threads, 4096, [&](std::size_t, std::size_t begin, std::size_t end) {
    std::vector<std::uint32_t> index(wanted);
    std::vector<float> d2(wanted);
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t found = tree.knnSearch(points[i].data(), wanted, index.data(), d2.data());
      mean[i] = mean_of_smallest(d2.data(), found);
    }
  });
  return mean;
}

std::vector<float> mean_neighbour_distances(const std::vector<Eigen::Vector3f>& points, int k, int threads,
                                            NeighbourSearchStats* stats) {
  const std::size_t n = points.size();
  check_neighbour_count(n, k);
  const std::size_t wanted = static_cast<std::size_t>(k) + 1;
  // A cell of (k + 1) / 2 points makes the disc of radius h around a point on a flat surface hold
  // about 1.6 k: the k-th neighbour then usually lies inside the block's guaranteed reach.
  const Grid g = build_grid(points, 0.5 * static_cast<double>(wanted));
  const std::size_t cells = g.start.size() - 1;
  std::vector<float> mean(n);
  const int parts = std::max(1, std::min(threads, static_cast<int>(n / 4096) + 1));
  std::vector<std::size_t> alone(parts, 0);
  in_parallel(static_cast<std::size_t>(parts), parts, 1, [&](std::size_t part, std::size_t, std::size_t) {
    Scratch s, wide;
    // The last k-th squared distance: neighbouring points have about the same.
    float guess = std::numeric_limits<float>::infinity();
    // A part takes the cells whose first point lies in its share of the points.
    const std::size_t first_point = n * part / parts, end_point = n * (part + 1) / parts;
    std::size_t c = std::lower_bound(g.start.begin(), g.start.end() - 1, first_point) - g.start.begin();
    for (; c < cells && g.start[c] < end_point; ++c) {
      if (g.start[c] == g.start[c + 1]) continue;
      const Eigen::Array3i cell(static_cast<int>(c % g.dims.x()), static_cast<int>(c / g.dims.x() % g.dims.y()),
                                static_cast<int>(c / (static_cast<std::size_t>(g.dims.x()) * g.dims.y())));
      s.gather(g, (cell - 1).max(0), (cell + 1).min(g.dims - 1));
      const std::size_t count = s.cx.size();
      for (std::uint32_t p_sorted = g.start[c]; p_sorted < g.start[c + 1]; ++p_sorted) {
        const Eigen::Array3f p(g.x[p_sorted], g.y[p_sorted], g.z[p_sorted]);
        const std::uint32_t i = g.original[p_sorted];
        const float reach = reach_of(g, cell, 1, p);
        bool answered = false;
        float bound = std::numeric_limits<float>::infinity();
        if (count >= wanted) {
          s.distances_to(p, count);
          const Smallest m = smallest_of(s.d2.data(), count, wanted, guess, s.roots.data());
          guess = m.largest;
          bound = m.largest;
          if (reach > 0.0f && m.largest <= reach * reach) {
            mean[i] = m.mean;
            answered = true;
          }
        }
        if (!answered) {
          mean[i] = answer_alone(g, cell, p, wanted, bound, &wide);
          ++alone[part];
        }
      }
    }
  });
  if (stats != nullptr) {
    stats->alone = 0;
    for (std::size_t a : alone) stats->alone += a;
    stats->from_block = n - stats->alone;
  }
  return mean;
}

}  // namespace seil::sensors
