// Uniform-grid spatial index over circles (agents' bounding circles). Rebuilt each control step.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/geometry.hpp"

namespace arvo {

class SpatialIndex {
 public:
  /// Rebuilds over the given circles with a cell size (m) > 0.
  void build(const std::vector<Circle>& items, double cell_size);
  /// Indices of items whose circle comes within `radius` of `centre`, ascending order.
  void query(Vec2 centre, double radius, std::vector<int>& out) const;
  const std::vector<Circle>& items() const { return items_; }

 private:
  std::vector<Circle> items_;
  double cell_ = 5.0;
  double max_r_ = 0.0;
  Vec2 origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_start_;  ///< CSR layout: cell -> [start, start+count)
  std::vector<int> cell_items_;
};

}  // namespace arvo
