#include "seil/sensors/neighbour_distances.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

// Squared distances from (px, py, pz) to count candidates; compiled for AVX2 too, chosen at run
// time, since the default x86-64 target has 4-wide vectors only.
__attribute__((target_clones("avx2", "default"))) void squared_distances(const float* cx, const float* cy,
                                                                         const float* cz, std::size_t count, float px,
                                                                         float py, float pz, float* d2) {
  for (std::size_t j = 0; j < count; ++j) {
    const float dx = cx[j] - px, dy = cy[j] - py, dz = cz[j] - pz;
    d2[j] = dx * dx + dy * dy + dz * dz;
  }
}

struct Smallest {
  float mean = 0.0f;     // the mean root of the wanted smallest values (over wanted - 1)
  float largest = 0.0f;  // the largest of them
};

// The `wanted` smallest of values[0, count) (count >= wanted), every value at most `top`. A
// counting pass into buckets of equal width finds the bucket that holds the wanted-th value;
// only that bucket's few values need ordering. A general selection (std::nth_element) spends
// most of its time on mispredicted branches at these sizes (a few hundred values), so every loop
// here is free of data-dependent branches.
Smallest smallest_of(const float* values, std::size_t count, std::size_t wanted, float top,
                     std::vector<std::uint8_t>* bucket_of, std::vector<float>* scratch) {
  constexpr int kBuckets = 64;
  Smallest out;
  if (!(top > 0.0f)) return out;  // all at 0: duplicates of the point
  std::uint32_t in_bucket[kBuckets] = {};
  bucket_of->resize(count);
  std::uint8_t* bucket = bucket_of->data();
  const float scale = kBuckets / top;
  for (std::size_t j = 0; j < count; ++j) {
    const int b = std::min(static_cast<int>(values[j] * scale), kBuckets - 1);
    bucket[j] = static_cast<std::uint8_t>(b);
    ++in_bucket[b];
  }
  std::size_t need = wanted;
  int edge = 0;
  while (in_bucket[edge] < need) need -= in_bucket[edge++];

  // The roots of the values below the edge bucket (the rest 0), in a loop that vectorises (this
  // file is compiled without errno from sqrt), then summed in double on four chains.
  scratch->resize(2 * count + 4);
  float* roots = scratch->data();
  float* boundary = roots + count + 4;
  const float below_edge = static_cast<float>(edge);
  for (std::size_t j = 0; j < count; ++j) roots[j] = values[j] * scale < below_edge ? std::sqrt(values[j]) : 0.0f;
  for (std::size_t j = count; j < count + 4; ++j) roots[j] = 0.0f;
  double sum[4] = {0.0, 0.0, 0.0, 0.0};
  for (std::size_t j = 0; j < count; j += 4) {
    sum[0] += roots[j];
    sum[1] += roots[j + 1];
    sum[2] += roots[j + 2];
    sum[3] += roots[j + 3];
  }
  std::size_t on_edge = 0;
  for (std::size_t j = 0; j < count; ++j) {
    boundary[on_edge] = values[j];
    on_edge += bucket[j] == edge;
  }
  std::nth_element(boundary, boundary + (need - 1), boundary + on_edge);
  out.largest = boundary[need - 1];
  for (std::size_t j = 0; j < need; ++j) sum[j & 3] += std::sqrt(boundary[j]);
  out.mean = static_cast<float>((sum[0] + sum[1] + sum[2] + sum[3]) / static_cast<double>(wanted - 1));
  return out;
}

// One query's scratch space, kept across queries.
struct Scratch {
  std::vector<float> cx, cy, cz, d2, kept, selection;
  std::vector<std::uint8_t> bucket_of;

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
    s->d2.resize(count);
    squared_distances(s->cx.data(), s->cy.data(), s->cz.data(), count, p.x(), p.y(), p.z(), s->d2.data());
    const float top = *std::max_element(s->d2.begin(), s->d2.end());
    const Smallest m = smallest_of(s->d2.data(), count, wanted, top, &s->bucket_of, &s->selection);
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
    // A part takes the cells whose first point lies in its share of the points.
    const std::size_t first_point = n * part / parts, end_point = n * (part + 1) / parts;
    std::size_t c = std::lower_bound(g.start.begin(), g.start.end() - 1, first_point) - g.start.begin();
    Scratch s, wide;
    // The last k-th squared distance, grown: neighbouring points have about the same.
    float guess = std::numeric_limits<float>::infinity();
    for (; c < cells && g.start[c] < end_point; ++c) {
      if (g.start[c] == g.start[c + 1]) continue;
      const Eigen::Array3i cell(static_cast<int>(c % g.dims.x()), static_cast<int>(c / g.dims.x() % g.dims.y()),
                                static_cast<int>(c / (static_cast<std::size_t>(g.dims.x()) * g.dims.y())));
      s.gather(g, (cell - 1).max(0), (cell + 1).min(g.dims - 1));
      const std::size_t count = s.cx.size();
      s.d2.resize(count);
      s.kept.resize(count);
      for (std::uint32_t p_sorted = g.start[c]; p_sorted < g.start[c + 1]; ++p_sorted) {
        const Eigen::Array3f p(g.x[p_sorted], g.y[p_sorted], g.z[p_sorted]);
        const std::uint32_t i = g.original[p_sorted];
        const float reach = reach_of(g, cell, 1, p);
        bool answered = false;
        float bound = std::numeric_limits<float>::infinity();
        if (count >= wanted) {
          squared_distances(s.cx.data(), s.cy.data(), s.cz.data(), count, p.x(), p.y(), p.z(), s.d2.data());
          std::size_t below = 0;
          for (std::size_t j = 0; j < count; ++j) {
            s.kept[below] = s.d2[j];
            below += s.d2[j] <= guess;
          }
          const float* values = s.kept.data();
          float top = guess;
          if (below < wanted) {
            values = s.d2.data();
            below = count;
            top = *std::max_element(s.d2.begin(), s.d2.end());
          }
          const Smallest m = smallest_of(values, below, wanted, top, &s.bucket_of, &s.selection);
          guess = 1.44f * m.largest;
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
