// Disjoint sets over 0..n-1 (path halving; the smaller index becomes the root, so components are
// named by their first element and results do not depend on the order of the unions' calls).
#pragma once

#include <algorithm>
#include <numeric>
#include <vector>

namespace nook {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Unite(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace nook
