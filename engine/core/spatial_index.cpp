// Uniform grid over circle centres in CSR layout; queries are exact and return sorted indices.
#include "engine/core/spatial_index.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace arvo {
namespace {

// Cell budget: a few cells per item keeps memory linear even when items are spread far apart
// (the grid grows coarser instead of larger).
constexpr double kCellsPerItem = 4.0;
constexpr double kMinCellBudget = 1024.0;
constexpr double kMaxCellBudget = double(1 << 22);
// Sets this large size the grid from a trimmed bounding box (outer 1% per side dropped).
constexpr int kTrimMinItems = 64;
constexpr double kTrimFraction = 0.01;

bool usable(const Circle& c) { return isFinite(c.c) && std::isfinite(c.r); }

// The one exact predicate shared by every path (and by the brute-force tests).
bool withinReach(const Circle& item, Vec2 centre, double radius) {
  return norm(item.c - centre) <= radius + item.r;
}

// Cell coordinate of a world coordinate, clamped into [0, n-1]; safe for huge or infinite input.
int cellCoord(double x, double origin, double cell, int n) {
  const double f = std::floor((x - origin) / cell);
  if (!(f > 0.0)) return 0;  // also catches NaN
  if (f >= double(n - 1)) return n - 1;
  return int(f);
}

}  // namespace

void SpatialIndex::build(const std::vector<Circle>& items, double cell_size) {
  items_ = items;
  max_r_ = 0.0;
  std::vector<double> xs, ys;
  xs.reserve(items_.size());
  ys.reserve(items_.size());
  for (const Circle& it : items_) {
    if (!usable(it)) continue;
    xs.push_back(it.c.x);
    ys.push_back(it.c.y);
    max_r_ = std::max(max_r_, it.r);
  }
  const int usable_count = int(xs.size());

  // Grid area: the centres' bounding box, trimmed by kTrimFraction per side for larger sets so a
  // few far-away items cannot coarsen the grid for everyone. Items outside the area are clamped
  // into the border cells, which keeps queries exact (cell clamping is monotone).
  double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;
  if (usable_count > 0) {
    const std::size_t trim =
        usable_count >= kTrimMinItems ? std::size_t(kTrimFraction * usable_count) : 0;
    auto bounds = [trim](std::vector<double>& v, double& lo, double& hi) {
      std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(trim), v.end());
      lo = v[trim];
      const std::size_t top = v.size() - 1 - trim;
      std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(top), v.end());
      hi = v[top];
    };
    bounds(xs, min_x, max_x);
    bounds(ys, min_y, max_y);
  }

  cell_ = (cell_size > 0.0 && std::isfinite(cell_size)) ? cell_size : 5.0;
  origin_ = {min_x, min_y};
  const double span_x = max_x - min_x, span_y = max_y - min_y;
  if (!std::isfinite(span_x) || !std::isfinite(span_y)) {
    // Coordinates near the double range: one cell, queries test every item exactly.
    nx_ = ny_ = 1;
  } else {
    const double budget =
        std::min(kMaxCellBudget, std::max(kMinCellBudget, kCellsPerItem * usable_count));
    // Keep the per-axis count finite before multiplying the two.
    cell_ = std::max(cell_, std::max(span_x, span_y) / kMaxCellBudget);
    auto cellsAlong = [&](double span) { return std::floor(span / cell_) + 1.0; };
    double cx = cellsAlong(span_x), cy = cellsAlong(span_y);
    if (cx * cy > budget) {
      // Coarsen uniformly so the grid fits the budget (the loop absorbs floor() rounding).
      cell_ *= std::sqrt(cx * cy / budget);
      for (cx = cellsAlong(span_x), cy = cellsAlong(span_y); cx * cy > budget;
           cx = cellsAlong(span_x), cy = cellsAlong(span_y)) {
        cell_ *= 1.25;
      }
    }
    nx_ = std::max(1, int(cx));
    ny_ = std::max(1, int(cy));
  }

  // Counting sort of item indices by cell: items stay in ascending order inside each cell.
  const std::size_t cells = std::size_t(nx_) * std::size_t(ny_);
  cell_start_.assign(cells + 1, 0);
  for (const Circle& it : items_) {
    if (!usable(it)) continue;
    const int cell = cellCoord(it.c.y, origin_.y, cell_, ny_) * nx_ +
                     cellCoord(it.c.x, origin_.x, cell_, nx_);
    ++cell_start_[std::size_t(cell) + 1];
  }
  for (std::size_t i = 0; i < cells; ++i) cell_start_[i + 1] += cell_start_[i];
  cell_items_.resize(std::size_t(usable_count));
  // Fill cursor per cell: reuse the start array shifted by one, then restore it.
  for (int i = 0; i < int(items_.size()); ++i) {
    const Circle& it = items_[std::size_t(i)];
    if (!usable(it)) continue;
    const int cell = cellCoord(it.c.y, origin_.y, cell_, ny_) * nx_ +
                     cellCoord(it.c.x, origin_.x, cell_, nx_);
    cell_items_[std::size_t(cell_start_[std::size_t(cell)]++)] = i;
  }
  for (std::size_t i = cells; i > 0; --i) cell_start_[i] = cell_start_[i - 1];
  cell_start_[0] = 0;
}

void SpatialIndex::query(Vec2 centre, double radius, std::vector<int>& out) const {
  out.clear();
  if (cell_items_.empty() || !isFinite(centre) || std::isnan(radius)) return;

  const double reach = radius + max_r_;
  if (reach < 0.0) return;  // no item can satisfy |c - centre| <= radius + r <= reach
  // One spare cell per side absorbs rounding in the conservative cell range.
  const int x0 = std::max(0, cellCoord(centre.x - reach, origin_.x, cell_, nx_) - 1);
  const int x1 = std::min(nx_ - 1, cellCoord(centre.x + reach, origin_.x, cell_, nx_) + 1);
  const int y0 = std::max(0, cellCoord(centre.y - reach, origin_.y, cell_, ny_) - 1);
  const int y1 = std::min(ny_ - 1, cellCoord(centre.y + reach, origin_.y, cell_, ny_) + 1);

  const double cells_covered = double(x1 - x0 + 1) * double(y1 - y0 + 1);
  if (cells_covered >= double(cell_items_.size())) {
    // The range touches about as many cells as there are items: a linear scan is cheaper and
    // already yields ascending indices.
    for (int i = 0; i < int(items_.size()); ++i) {
      const Circle& it = items_[std::size_t(i)];
      if (usable(it) && withinReach(it, centre, radius)) out.push_back(i);
    }
    return;
  }
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const std::size_t cell = std::size_t(y) * std::size_t(nx_) + std::size_t(x);
      for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
        const int i = cell_items_[std::size_t(k)];
        if (withinReach(items_[std::size_t(i)], centre, radius)) out.push_back(i);
      }
    }
  }
  std::sort(out.begin(), out.end());
}

}  // namespace arvo
