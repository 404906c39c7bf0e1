#include "core/polygon_triangulation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace nook {

namespace {

// Twice the signed area of (a, b, c): > 0 when they turn counter-clockwise.
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Inside or on the boundary of triangle (a, b, c), whichever its winding.
bool InTriangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                const Eigen::Vector2d& p) {
  const double d1 = Cross(a, b, p), d2 = Cross(b, c, p), d3 = Cross(c, a, p);
  const bool negative = d1 < 0 || d2 < 0 || d3 < 0, positive = d1 > 0 || d2 > 0 || d3 > 0;
  return !(negative && positive);
}

double RingSignedArea(const std::vector<Eigen::Vector2d>& ring) {
  double twice = 0;
  for (size_t i = 1; i + 1 < ring.size(); ++i) twice += Cross(ring[0], ring[i], ring[i + 1]);
  return twice / 2;
}

// The polygon as one circular doubly linked list of corners in an array: bridging a hole and
// clipping an ear relink in O(1), and a bridge duplicates its two ends.
class EarClipper {
 public:
  struct Corner {
    int index;  // into the caller's numbering of the rings' points
    Eigen::Vector2d p;
    int prev, next;
  };

  // Links `ring` (indices and points, at least 3) into a new cycle; returns one of its corners.
  int AddRing(const std::vector<int>& indices, const std::vector<Eigen::Vector2d>& points) {
    const int first = static_cast<int>(corners_.size());
    const int n = static_cast<int>(indices.size());
    for (int k = 0; k < n; ++k) {
      corners_.push_back({indices[k], points[k], first + (k + n - 1) % n, first + (k + 1) % n});
    }
    return first;
  }

  const Corner& at(int c) const { return corners_[c]; }

  // Joins the hole cycle at `hole` (its rightmost corner) to the outer cycle at `start`; false
  // when no outer corner is in sight.
  bool Bridge(int hole, int start) {
    const int bridge = FindBridge(hole, start);
    if (bridge < 0) return false;
    const int bridge_copy = Copy(bridge), hole_copy = Copy(hole);
    const int after_bridge = corners_[bridge].next, before_hole = corners_[hole].prev;
    Link(bridge, hole);
    Link(before_hole, hole_copy);
    Link(hole_copy, bridge_copy);
    Link(bridge_copy, after_bridge);
    return true;
  }

  // Removes repeated and collinear corners around the cycle of `start`; returns a corner of what
  // is left, -1 when fewer than 3 remain.
  int Filter(int start) {
    int p = start, end = start;
    bool again;
    do {
      again = false;
      const Corner& c = corners_[p];
      if (c.p == corners_[c.next].p || Cross(corners_[c.prev].p, c.p, corners_[c.next].p) == 0) {
        const int prev = c.prev;
        Remove(p);
        p = end = prev;
        if (corners_[p].next == p || corners_[corners_[p].next].next == p) return -1;
        again = true;
      } else {
        p = c.next;
      }
    } while (again || p != end);
    return end;
  }

  // Clips ears off the cycle of `start` until a triangle is left, appending them (counter-
  // clockwise) to *result.
  void Clip(int start, PolygonTriangulation* result) {
    int ear = start, stop = start;
    bool filtered = false;
    while (corners_[ear].prev != corners_[ear].next) {
      const int prev = corners_[ear].prev, next = corners_[ear].next;
      if (IsEar(ear)) {
        result->triangles.emplace_back(corners_[prev].index, corners_[ear].index, corners_[next].index);
        Remove(ear);
        ear = stop = corners_[next].next;
        filtered = false;
        continue;
      }
      ear = next;
      if (ear != stop) continue;
      // A whole round without an ear: first drop corners that clipping made collinear, then
      // (a ring that crosses itself) clip a convex corner anyway so the loop ends.
      if (!filtered) {
        ear = stop = Filter(ear);
        if (ear < 0) return;
        filtered = true;
        continue;
      }
      int convex = ear;
      while (Cross(corners_[corners_[convex].prev].p, corners_[convex].p, corners_[corners_[convex].next].p) <= 0) {
        convex = corners_[convex].next;
        if (convex == ear) return;  // nothing convex: no area left
      }
      const int a = corners_[convex].prev, c = corners_[convex].next;
      result->triangles.emplace_back(corners_[a].index, corners_[convex].index, corners_[c].index);
      ++result->forced_clips;
      Remove(convex);
      ear = stop = c;
      filtered = false;
    }
  }

 private:
  int Copy(int c) {
    corners_.push_back(corners_[c]);
    return static_cast<int>(corners_.size()) - 1;
  }
  void Link(int a, int b) {
    corners_[a].next = b;
    corners_[b].prev = a;
  }
  void Remove(int c) { Link(corners_[c].prev, corners_[c].next); }

  // The corner b is convex and no reflex corner of the rest lies in the triangle (prev, b, next):
  // a reflex corner inside is the only way the boundary can enter it. A corner at prev's place
  // (the other end of a bridge) does not count.
  bool IsEar(int b) const {
    const Corner& corner = corners_[b];
    const Eigen::Vector2d &a = corners_[corner.prev].p, &c = corners_[corner.next].p;
    if (Cross(a, corner.p, c) <= 0) return false;
    for (int p = corners_[corner.next].next; p != corner.prev; p = corners_[p].next) {
      const Corner& q = corners_[p];
      if (q.p != a && InTriangle(a, corner.p, c, q.p) && Cross(corners_[q.prev].p, q.p, corners_[q.next].p) <= 0) {
        return false;
      }
    }
    return true;
  }

  // Whether `b` lies inside the polygon near corner `a`, between its two edges.
  bool LocallyInside(int a, const Eigen::Vector2d& b) const {
    const Eigen::Vector2d &prev = corners_[corners_[a].prev].p, &p = corners_[a].p, &next = corners_[corners_[a].next].p;
    return Cross(prev, p, next) > 0 ? Cross(p, b, next) <= 0 && Cross(p, prev, b) <= 0
                                    : Cross(p, b, prev) > 0 || Cross(p, next, b) > 0;
  }

  // Between two corners at one place (the ends of earlier bridges), whether m's wedge holds p's.
  bool SectorContainsSector(int m, int p) const {
    return Cross(corners_[corners_[m].prev].p, corners_[m].p, corners_[corners_[p].prev].p) > 0 &&
           Cross(corners_[corners_[p].next].p, corners_[m].p, corners_[corners_[m].next].p) > 0;
  }

  // Eberly's bridge: the outer edge first hit by a ray from the hole's rightmost corner towards
  // +x, then, of the corners inside the triangle (corner, hit, edge end), the one at the least
  // angle to the ray, which the hole can see.
  int FindBridge(int hole, int start) const {
    const Eigen::Vector2d h = corners_[hole].p;
    double hit_x = -std::numeric_limits<double>::infinity();
    double nearest = std::numeric_limits<double>::infinity();
    int m = -1;
    int p = start;
    do {
      const Eigen::Vector2d &a = corners_[p].p, &b = corners_[corners_[p].next].p;
      // The outer cycle runs counter-clockwise: to the right of the hole its edges go up.
      if (a.y() <= h.y() && h.y() <= b.y() && a.y() != b.y()) {
        const double x = a.x() + (h.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
        if (x >= h.x() && x < nearest) {
          nearest = hit_x = x;
          m = a.x() > b.x() ? p : corners_[p].next;
          if (x == h.x()) return m;  // the hole touches this edge
        }
      }
      p = corners_[p].next;
    } while (p != start);
    if (m < 0) return -1;
    const Eigen::Vector2d end = corners_[m].p;
    const Eigen::Vector2d hit(hit_x, h.y());
    double tan_min = std::numeric_limits<double>::infinity();
    const int stop = m;
    p = m;
    do {
      const Eigen::Vector2d& q = corners_[p].p;
      if (h.x() <= q.x() && q.x() <= end.x() && h.x() != q.x() && InTriangle(h, hit, end, q)) {
        const double tan = std::abs(h.y() - q.y()) / (q.x() - h.x());
        if (LocallyInside(p, h) &&
            (tan < tan_min ||
             (tan == tan_min && (q.x() < corners_[m].p.x() || (q.x() == corners_[m].p.x() && SectorContainsSector(m, p)))))) {
          m = p;
          tan_min = tan;
        }
      }
      p = corners_[p].next;
    } while (p != stop);
    return m;
  }

  std::vector<Corner> corners_;
};

}  // namespace

PolygonTriangulation TriangulatePolygon(const std::vector<std::vector<Eigen::Vector2d>>& rings) {
  PolygonTriangulation result;
  if (rings.empty()) return result;
  // Each ring without repeated corners (nor the first repeated at the end), outer counter-
  // clockwise, holes clockwise; `reversed` remembers that the outer ring came clockwise.
  struct Ring {
    std::vector<int> indices;
    std::vector<Eigen::Vector2d> points;
  };
  std::vector<Ring> cleaned;
  bool reversed = false;
  int numbered = 0;
  for (size_t r = 0; r < rings.size(); ++r) {
    Ring ring;
    for (size_t k = 0; k < rings[r].size(); ++k) {
      if (ring.points.empty() || rings[r][k] != ring.points.back()) {
        ring.indices.push_back(numbered + static_cast<int>(k));
        ring.points.push_back(rings[r][k]);
      }
    }
    numbered += static_cast<int>(rings[r].size());
    while (ring.points.size() > 1 && ring.points.back() == ring.points.front()) {
      ring.points.pop_back();
      ring.indices.pop_back();
    }
    const double area = ring.points.size() >= 3 ? RingSignedArea(ring.points) : 0.0;
    if (area == 0) {
      if (r == 0) return result;
      ++result.holes_dropped;
      continue;
    }
    if ((r == 0) == (area < 0)) {
      std::reverse(ring.points.begin(), ring.points.end());
      std::reverse(ring.indices.begin(), ring.indices.end());
      if (r == 0) reversed = true;
    }
    cleaned.push_back(std::move(ring));
  }

  EarClipper clipper;
  int outer = clipper.AddRing(cleaned[0].indices, cleaned[0].points);
  // Holes from the rightmost leftwards, so each bridge sees the outer ring or a hole already joined.
  std::vector<std::pair<double, int>> holes;  // (x of the rightmost corner, that corner)
  for (size_t r = 1; r < cleaned.size(); ++r) {
    const int first = clipper.AddRing(cleaned[r].indices, cleaned[r].points);
    int rightmost = first;
    for (size_t k = 1; k < cleaned[r].points.size(); ++k) {
      const Eigen::Vector2d& p = cleaned[r].points[k];
      const Eigen::Vector2d& best = clipper.at(rightmost).p;
      if (p.x() > best.x() || (p.x() == best.x() && p.y() < best.y())) rightmost = first + static_cast<int>(k);
    }
    holes.emplace_back(clipper.at(rightmost).p.x(), rightmost);
  }
  std::sort(holes.begin(), holes.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [x, hole] : holes) {
    if (!clipper.Bridge(hole, outer)) ++result.holes_dropped;
  }
  outer = clipper.Filter(outer);
  if (outer >= 0) clipper.Clip(outer, &result);
  if (reversed) {
    for (Eigen::Vector3i& t : result.triangles) std::swap(t[1], t[2]);
  }
  return result;
}

Eigen::Vector3d NewellNormal(const std::vector<Eigen::Vector3d>& ring) {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  if (ring.size() < 3) return normal;
  // Relative to the first corner: CRS coordinates of 10^6 m would cancel away the millimetres.
  const Eigen::Vector3d origin = ring[0];
  for (size_t i = 0; i < ring.size(); ++i) {
    normal += (ring[i] - origin).cross(ring[(i + 1) % ring.size()] - origin);
  }
  return normal;
}

PolygonTriangulation TriangulatePolygon(const std::vector<std::vector<Eigen::Vector3d>>& rings) {
  if (rings.empty()) return {};
  const Eigen::Vector3d normal = NewellNormal(rings[0]);
  if (!(normal.norm() > 0)) return {};
  const Eigen::Vector3d n = normal.normalized();
  // A right-handed basis (u, v, n): rings[0] runs counter-clockwise in (u, v).
  const Eigen::Vector3d helper = std::abs(n.x()) > 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d u = helper.cross(n).normalized();
  const Eigen::Vector3d v = n.cross(u);
  const Eigen::Vector3d origin = rings[0][0];
  std::vector<std::vector<Eigen::Vector2d>> projected(rings.size());
  for (size_t r = 0; r < rings.size(); ++r) {
    projected[r].reserve(rings[r].size());
    for (const Eigen::Vector3d& p : rings[r]) projected[r].emplace_back((p - origin).dot(u), (p - origin).dot(v));
  }
  return TriangulatePolygon(projected);
}

}  // namespace nook
