#include "planner/tour_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "core/error.h"

namespace nook::planner {
namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}
constexpr double kEps = 1e-9;

// The smallest change of cost that counts, relative to the costs it is computed from: with
// infeasible transitions (kInfeasibleCost = 1e15) in a sum, rounding alone moves it by ~0.1, and an
// absolute epsilon would take such noise for gains and never stop improving.
double Tolerance(double a, double b, double c = 0.0, double d = 0.0) {
  return kEps * std::max({1.0, std::abs(a), std::abs(b), std::abs(c), std::abs(d)});
}

// The tour as a cyclic array of ends: node pairs sit at positions (2k, 2k+1), the even one is the
// entry in array direction, the odd one the exit. A 2-opt move reverses an even-aligned block of
// even length, which keeps that invariant, so "same side of its transition edge" is a parity test.
class LocalSearch {
 public:
  LocalSearch(const TourProblem& problem, const TourOptions& options)
      : p_(problem), m_(problem.num_ends()), rng_(options.seed) {
    BuildNeighbours(options.neighbours);
  }

  void SetTour(const std::vector<int>& entries) {
    tour_.resize(m_);
    pos_.resize(m_);
    for (size_t k = 0; k < entries.size(); ++k) {
      tour_[2 * k] = entries[k];
      tour_[2 * k + 1] = entries[k] ^ 1;
    }
    for (int i = 0; i < m_; ++i) pos_[tour_[i]] = i;
    cost_ = TourCost(p_, Entries());
    active_.assign(m_, 0);
  }

  std::vector<int> Entries() const {
    // Rotate so the depot (node 0) comes first, read in array direction.
    std::vector<int> entries;
    const int start = pos_[0] & ~1;
    for (int k = 0; k < m_; k += 2) entries.push_back(tour_[(start + k) % m_]);
    return entries;
  }

  double cost() const { return cost_; }

  void Optimise() {
    for (int i = 0; i < m_; ++i) Push(tour_[i]);
    Run();
  }

  // Iterated local search: swap two short adjacent segments, re-optimise around them, keep the
  // result when it is no worse.
  int64_t Iterate(double time_limit_s, int64_t max_kicks, int max_segment, Clock::time_point start) {
    const int n = m_ / 2;
    if (n < 4) return 0;
    std::vector<int> best_tour = tour_, best_pos = pos_;
    double best_cost = cost_;
    const int max_len = std::max(1, std::min(max_segment, (n - 2) / 3));
    int64_t kicks = 0;
    std::uniform_int_distribution<int> start_dist(0, n - 1), len_dist(1, max_len);
    while ((max_kicks < 0 || kicks < max_kicks) && SecondsSince(start) < time_limit_s) {
      ++kicks;
      Kick(2 * start_dist(rng_), len_dist(rng_), len_dist(rng_));
      Run();
      if (cost_ < best_cost - Tolerance(best_cost, cost_)) {
        best_cost = cost_;
        best_tour = tour_;
        best_pos = pos_;
      } else if (cost_ > best_cost + Tolerance(best_cost, cost_)) {
        tour_ = best_tour;
        pos_ = best_pos;
        cost_ = best_cost;
      }
    }
    tour_ = best_tour;
    pos_ = best_pos;
    cost_ = best_cost;
    return kicks;
  }

 private:
  double C(int a, int b) const { return p_.Cost(a, b); }
  int At(int i) const { return tour_[((i % m_) + m_) % m_]; }
  // The end across the transition edge of `e`.
  int T(int e) const {
    const int i = pos_[e];
    return (i & 1) ? tour_[i + 1 == m_ ? 0 : i + 1] : tour_[i == 0 ? m_ - 1 : i - 1];
  }

  void BuildNeighbours(int k) {
    k_ = std::max(2, std::min(k, m_ - 2));
    nbr_.assign(static_cast<size_t>(m_) * k_, 0);
    std::vector<std::pair<double, int>> row;
    for (int a = 0; a < m_; ++a) {
      row.clear();
      for (int b = 0; b < m_; ++b) {
        if ((b >> 1) != (a >> 1)) row.emplace_back(C(a, b), b);
      }
      std::partial_sort(row.begin(), row.begin() + k_, row.end());
      for (int j = 0; j < k_; ++j) nbr_[static_cast<size_t>(a) * k_ + j] = row[j].second;
    }
  }

  void Push(int e) {
    if (!active_[e]) {
      active_[e] = 1;
      queue_.push_back(e);
    }
  }

  void Run() {
    while (!queue_.empty()) {
      const int a = queue_.back();
      queue_.pop_back();
      active_[a] = 0;
      if (Improve2Opt(a) || ImproveOrOpt(a)) Push(a);
    }
  }

  // Reverses the cyclic positions i..i+len-1.
  void Reverse(int i, int len) {
    int lo = i, hi = i + len - 1;
    for (int k = 0; k < len / 2; ++k, ++lo, --hi) {
      const int a = ((lo % m_) + m_) % m_, b = ((hi % m_) + m_) % m_;
      std::swap(tour_[a], tour_[b]);
      pos_[tour_[a]] = a;
      pos_[tour_[b]] = b;
    }
  }

  // Removes (x, T(x)), (y, T(y)); adds (x, y), (T(x), T(y)). x, y on the same side (parity).
  void Move2Opt(int x, int y) {
    if ((pos_[x] & 1) == 0) {
      x = T(x);
      y = T(y);
    }
    const int i = pos_[x], j = pos_[y];
    const int len = ((j - i) % m_ + m_) % m_;  // block i+1..j
    if (len <= m_ - len) Reverse(i + 1, len);
    else Reverse(j + 1, m_ - len);
  }

  bool Improve2Opt(int a) {
    const int ta = T(a);
    const double d_ata = C(a, ta);
    const int* nb = &nbr_[static_cast<size_t>(a) * k_];
    for (int k = 0; k < k_; ++k) {
      const int c = nb[k];
      const double d_ac = C(a, c);
      if (d_ac >= d_ata - kEps) break;
      if ((pos_[c] & 1) != (pos_[a] & 1)) continue;
      const int tc = T(c);
      if (tc == a) continue;
      const double d_tatc = C(ta, tc), d_ctc = C(c, tc);
      const double delta = d_ac + d_tatc - d_ata - d_ctc;
      if (delta < -Tolerance(d_ac, d_tatc, d_ata, d_ctc)) {
        Move2Opt(a, c);
        cost_ += delta;
        for (int e : {a, ta, c, tc}) Push(e);
        return true;
      }
    }
    return false;
  }

  // Moves the 1-3 nodes that start at `u` (the end next to P = T(u)) between another edge.
  bool ImproveOrOpt(int u) {
    const int n = m_ / 2;
    const int i = pos_[u];
    const int dir = (i & 1) ? -1 : 1;  // direction away from P
    const int pp = T(u);
    for (int len = 1; len <= 3 && len + 3 <= n; ++len) {
      const int v = At(i + dir * (2 * len - 1));
      const int nn = At(i + dir * 2 * len);
      const double d_ppu = C(pp, u), d_vnn = C(v, nn), d_ppnn = C(pp, nn);
      const double gain = d_ppu + d_vnn - d_ppnn;
      if (gain <= Tolerance(d_ppu, d_vnn, d_ppnn)) continue;
      auto in_segment = [&](int e) {
        const int off = ((pos_[e] - i) * dir % m_ + m_) % m_;
        return off < 2 * len;
      };
      for (int side = 0; side < 2; ++side) {
        const int s = side == 0 ? u : v, other = side == 0 ? v : u;
        const int* nb = &nbr_[static_cast<size_t>(s) * k_];
        for (int k = 0; k < k_; ++k) {
          const int c = nb[k];
          const double d_sc = C(s, c);
          if (d_sc >= gain - kEps) break;
          if (c == pp || c == nn || in_segment(c)) continue;
          const int d = T(c);
          if (d == pp || d == nn) continue;
          const double d_od = C(other, d), d_cd = C(c, d);
          const double delta = d_sc + d_od - d_cd - gain;
          if (delta >= -Tolerance(d_sc, d_od, d_cd, std::max({d_ppu, d_vnn, d_ppnn}))) continue;
          // In the reading where P -> u, the target edge reads p -> q.
          const bool c_first = pos_[d] == (pos_[c] + 1) % m_;
          const int p = (c_first == (dir == 1)) ? c : d;
          const int q = p == c ? d : c;
          const bool forward = (s == u && c == p) || (s == v && c == q);
          Move2Opt(pp, p);  // P p ... N v..u q
          Move2Opt(pp, nn);  // P N ... p v..u q
          if (forward) Move2Opt(p, u);  // p u..v q
          cost_ += delta;
          for (int e : {pp, nn, u, v, c, d}) Push(e);
          return true;
        }
      }
    }
    return false;
  }

  // Swaps the segments of l1 and l2 nodes starting at (even) position s.
  void Kick(int s, int l1, int l2) {
    const int len = 2 * (l1 + l2);
    if (len + 2 > m_) return;
    const int prev = At(s - 1), next = At(s + len);
    const int b0 = At(s), b1 = At(s + 2 * l1 - 1), c0 = At(s + 2 * l1), c1 = At(s + len - 1);
    cost_ += C(prev, c0) + C(c1, b0) + C(b1, next) - C(prev, b0) - C(b1, c0) - C(c1, next);
    buffer_.resize(len);
    for (int k = 0; k < len; ++k) buffer_[k] = At(s + k);
    std::rotate(buffer_.begin(), buffer_.begin() + 2 * l1, buffer_.end());
    for (int k = 0; k < len; ++k) {
      const int at = (s + k) % m_;
      tour_[at] = buffer_[k];
      pos_[buffer_[k]] = at;
    }
    for (int e : {prev, next, b0, b1, c0, c1}) Push(e);
  }

  const TourProblem& p_;
  int m_;
  int k_ = 0;
  std::vector<int> nbr_;
  std::vector<int> tour_, pos_, queue_, buffer_;
  std::vector<char> active_;
  double cost_ = 0.0;
  std::mt19937_64 rng_;
};

// Nearest neighbour on ends: from the current exit, the cheapest entry of an unvisited node.
std::vector<int> NearestNeighbourTour(const TourProblem& problem) {
  const int n = problem.num_nodes();
  std::vector<char> visited(n, 0);
  std::vector<int> entries = {0};
  visited[0] = 1;
  int exit_end = 1;
  for (int step = 1; step < n; ++step) {
    int best = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int node = 1; node < n; ++node) {
      if (visited[node]) continue;
      for (int e : {2 * node, 2 * node + 1}) {
        const double c = problem.Cost(exit_end, e);
        if (c < best_cost) {
          best_cost = c;
          best = e;
        }
      }
    }
    entries.push_back(best);
    visited[best >> 1] = 1;
    exit_end = best ^ 1;
  }
  return entries;
}

}  // namespace

void TourOptions::Check() const {
  if (!(time_limit_s >= 0.0)) throw InputError("tour: time_limit_s must be >= 0");
  if (neighbours < 2) throw InputError("tour: neighbours must be >= 2");
  if (max_kick_segment < 1) throw InputError("tour: max_kick_segment must be >= 1");
  if (exact_max_nodes > 16) throw InputError("tour: exact_max_nodes must be <= 16 (DP memory)");
}

TourProblem TourProblem::FromMatrix(int num_nodes, std::vector<double> end_costs,
                                    std::vector<double> node_costs) {
  NOOK_CHECK(num_nodes >= 1);
  NOOK_CHECK(end_costs.size() == static_cast<size_t>(4) * num_nodes * num_nodes);
  NOOK_CHECK(node_costs.empty() || node_costs.size() == static_cast<size_t>(num_nodes));
  TourProblem problem;
  problem.num_nodes_ = num_nodes;
  problem.matrix_ = std::move(end_costs);
  problem.node_costs_ = std::move(node_costs);
  return problem;
}

TourProblem TourProblem::FromPoints(std::vector<Eigen::Vector2d> points, bool tsplib_round) {
  NOOK_CHECK(!points.empty());
  TourProblem problem;
  problem.num_nodes_ = static_cast<int>(points.size());
  problem.points_ = std::move(points);
  problem.round_ = tsplib_round;
  return problem;
}

double TourCost(const TourProblem& problem, const std::vector<int>& entries) {
  const int n = problem.num_nodes();
  NOOK_CHECK(static_cast<int>(entries.size()) == n) << entries.size() << " entries for " << n << " nodes";
  std::vector<char> seen(n, 0);
  double cost = 0.0;
  for (int k = 0; k < n; ++k) {
    const int node = entries[k] >> 1;
    NOOK_CHECK(node >= 0 && node < n && !seen[node]) << "not a tour at " << k;
    seen[node] = 1;
    cost += problem.NodeCost(node) + problem.Cost(entries[k] ^ 1, entries[(k + 1) % n]);
  }
  return cost;
}

TourResult SolveTourExact(const TourProblem& problem) {
  const auto start = Clock::now();
  const int n = problem.num_nodes();
  NOOK_CHECK(n <= 17) << "exact tour DP with " << n << " nodes";
  TourResult result;
  result.method = "exact-dp";
  result.exact = true;
  if (n == 1) {
    result.entries = {0};
  } else {
    const int m = n - 1;  // strips, node s + 1
    const int states = 2 * m;
    const size_t masks = size_t{1} << m;
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> dp(masks * states, inf);
    std::vector<int8_t> parent(masks * states, -1);
    auto entry = [](int state) { return 2 * (state / 2 + 1) + (state & 1); };
    for (int st = 0; st < states; ++st) dp[(size_t{1} << (st / 2)) * states + st] = problem.Cost(1, entry(st));
    for (size_t mask = 1; mask < masks; ++mask) {
      for (int st = 0; st < states; ++st) {
        const double base = dp[mask * states + st];
        if (base == inf) continue;
        const int exit_end = entry(st) ^ 1;
        for (int nx = 0; nx < states; ++nx) {
          const size_t bit = size_t{1} << (nx / 2);
          if (mask & bit) continue;
          const double value = base + problem.Cost(exit_end, entry(nx));
          double& slot = dp[(mask | bit) * states + nx];
          if (value < slot) {
            slot = value;
            parent[(mask | bit) * states + nx] = static_cast<int8_t>(st);
          }
        }
      }
    }
    double best = inf;
    int best_state = 0;
    for (int st = 0; st < states; ++st) {
      const double value = dp[(masks - 1) * states + st] + problem.Cost(entry(st) ^ 1, 0);
      if (value < best) {
        best = value;
        best_state = st;
      }
    }
    std::vector<int> reversed;
    size_t mask = masks - 1;
    for (int st = best_state; st >= 0;) {
      reversed.push_back(entry(st));
      const int prev = parent[mask * states + st];
      mask &= ~(size_t{1} << (st / 2));
      st = prev;
    }
    result.entries = {0};
    result.entries.insert(result.entries.end(), reversed.rbegin(), reversed.rend());
  }
  result.cost = TourCost(problem, result.entries);
  result.lower_bound = result.cost;
  result.feasible = result.cost < kInfeasibleCost;
  result.seconds = SecondsSince(start);
  return result;
}

TourResult SolveTourHeuristic(const TourProblem& problem, const TourOptions& options) {
  options.Check();
  const auto start = Clock::now();
  TourResult result;
  result.method = "ils";
  const int n = problem.num_nodes();
  if (n <= 3) {
    // Every order is the same cycle up to direction; try the 2^(n-1) end choices.
    TourResult exact = SolveTourExact(problem);
    exact.seconds = SecondsSince(start);
    return exact;
  }
  LocalSearch search(problem, options);
  search.SetTour(NearestNeighbourTour(problem));
  search.Optimise();
  // Leave a slice of the budget to the lower bound.
  const double bound_budget = options.lower_bound ? std::min(0.5, 0.15 * options.time_limit_s) : 0.0;
  result.kicks = search.Iterate(options.time_limit_s - bound_budget, options.max_kicks,
                                options.max_kick_segment, start);
  result.entries = search.Entries();
  result.cost = TourCost(problem, result.entries);
  result.feasible = result.cost < kInfeasibleCost;
  if (options.lower_bound) {
    result.lower_bound = TourLowerBound(problem, result.cost, std::max(0.02, bound_budget));
  }
  result.seconds = SecondsSince(start);
  return result;
}

TourResult SolveTour(const TourProblem& problem, const TourOptions& options) {
  if (problem.num_nodes() <= options.exact_max_nodes) return SolveTourExact(problem);
  return SolveTourHeuristic(problem, options);
}

double TourLowerBound(const TourProblem& problem, double upper_bound, double time_limit_s) {
  const auto start = Clock::now();
  const int n = problem.num_nodes();
  double node_sum = 0.0;
  for (int i = 0; i < n; ++i) node_sum += problem.NodeCost(i);
  if (n < 3) return n == 1 ? node_sum : node_sum + 2 * std::min({problem.Cost(0, 2), problem.Cost(0, 3)});
  // Node-level weights: the cheapest of the four end pairs.
  auto w = [&](int i, int j) {
    return std::min({problem.Cost(2 * i, 2 * j), problem.Cost(2 * i, 2 * j + 1),
                     problem.Cost(2 * i + 1, 2 * j), problem.Cost(2 * i + 1, 2 * j + 1)});
  };
  std::vector<double> pi(n, 0.0), key(n), best_pi;
  std::vector<int> parent(n), degree(n);
  std::vector<char> in_tree(n);
  double best = 0.0, lambda = 2.0;
  const double transition_ub = upper_bound - node_sum;
  int since_improvement = 0;
  for (int iter = 0; iter < 10000 && SecondsSince(start) < time_limit_s; ++iter) {
    // 1-tree: MST over nodes 1..n-1 (Prim) + the two cheapest edges of node 0.
    std::fill(in_tree.begin(), in_tree.end(), 0);
    std::fill(degree.begin(), degree.end(), 0);
    std::fill(key.begin(), key.end(), std::numeric_limits<double>::infinity());
    key[1] = 0.0;
    parent[1] = -1;
    double length = 0.0;
    for (int step = 1; step < n; ++step) {
      int u = -1;
      for (int v = 1; v < n; ++v) {
        if (!in_tree[v] && (u < 0 || key[v] < key[u])) u = v;
      }
      in_tree[u] = 1;
      length += key[u];
      if (parent[u] >= 0) {
        ++degree[u];
        ++degree[parent[u]];
      }
      for (int v = 1; v < n; ++v) {
        if (in_tree[v]) continue;
        const double c = w(u, v) + pi[u] + pi[v];
        if (c < key[v]) {
          key[v] = c;
          parent[v] = u;
        }
      }
    }
    double e1 = std::numeric_limits<double>::infinity(), e2 = e1;
    int v1 = -1, v2 = -1;
    for (int v = 1; v < n; ++v) {
      const double c = w(0, v) + pi[0] + pi[v];
      if (c < e1) {
        e2 = e1, v2 = v1;
        e1 = c, v1 = v;
      } else if (c < e2) {
        e2 = c, v2 = v;
      }
    }
    length += e1 + e2;
    degree[0] = 2;
    ++degree[v1];
    ++degree[v2];
    double pi_sum = 0.0, norm = 0.0;
    for (int v = 0; v < n; ++v) {
      pi_sum += pi[v];
      norm += (degree[v] - 2) * (degree[v] - 2);
    }
    const double bound = length - 2 * pi_sum;
    if (bound > best + 1e-9) {
      best = bound;
      since_improvement = 0;
    } else if (++since_improvement > std::max(10, n / 10)) {
      lambda *= 0.5;
      since_improvement = 0;
    }
    if (norm == 0 || lambda < 1e-6) break;  // a tour: the bound is tight
    const double step = lambda * std::max(1e-9, transition_ub - bound) / norm;
    for (int v = 0; v < n; ++v) pi[v] += step * (degree[v] - 2);
  }
  if (problem.integral()) best = std::ceil(best - 1e-6);
  return std::min(best, transition_ub) + node_sum;
}

TsplibInstance ReadTsplib(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read");
  TsplibInstance instance;
  int dimension = -1;
  std::string line;
  bool coords = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (coords) {
      if (line.rfind("EOF", 0) == 0) break;
      std::istringstream row(line);
      int id;
      double x, y;
      if (!(row >> id >> x >> y)) throw InputError(path + ": bad NODE_COORD_SECTION line \"" + line + "\"");
      instance.cities.emplace_back(x, y);
      continue;
    }
    const size_t colon = line.find(':');
    std::string key = line.substr(0, colon), value = colon == std::string::npos ? "" : line.substr(colon + 1);
    auto trim = [](std::string s) {
      s.erase(0, s.find_first_not_of(" \t"));
      s.erase(s.find_last_not_of(" \t") + 1);
      return s;
    };
    key = trim(key);
    value = trim(value);
    if (key == "NAME") instance.name = value;
    else if (key == "DIMENSION") dimension = std::stoi(value);
    else if (key == "EDGE_WEIGHT_TYPE" && value != "EUC_2D")
      throw InputError(path + ": EDGE_WEIGHT_TYPE " + value + " is not supported (EUC_2D only)");
    else if (key == "NODE_COORD_SECTION") coords = true;
  }
  if (instance.cities.empty()) throw InputError(path + ": no NODE_COORD_SECTION");
  if (dimension >= 0 && dimension != static_cast<int>(instance.cities.size()))
    throw InputError(path + ": DIMENSION " + std::to_string(dimension) + " but " +
                     std::to_string(instance.cities.size()) + " cities");
  return instance;
}

}  // namespace nook::planner
