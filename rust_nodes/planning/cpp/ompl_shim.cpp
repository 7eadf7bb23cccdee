// C interface over Debian's libompl (OMPL 1.5) for the snow_plan crate: Reeds-Shepp curves
// (distance, segments, interpolation) and an asymptotically optimal SE(2) planner (RRT*) in
// ReedsSheppStateSpace with state validity and cost from a costmap.
#include <ompl/base/PlannerTerminationCondition.h>
#include <mutex>
#include <ompl/base/ScopedState.h>
#include <ompl/base/objectives/StateCostIntegralObjective.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

extern "C" {

// OMPL's Reeds-Shepp distance between two SE(2) poses for turning radius r (metres).
double snow_rs_distance(double x0, double y0, double t0, double x1, double y1, double t1, double r) {
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(r);
  ob::ScopedState<ob::SE2StateSpace> a(space), b(space);
  a->setXY(x0, y0);
  a->setYaw(t0);
  b->setXY(x1, y1);
  b->setYaw(t1);
  return space->distance(a.get(), b.get());
}

// OMPL's Reeds-Shepp path: up to 5 segments, types (0 nop, 1 left, 2 straight, 3 right) and
// signed lengths (in units of r; negative = reverse). Returns the total length in metres.
double snow_rs_segments(double x0, double y0, double t0, double x1, double y1, double t1, double r, int* types, double* lengths) {
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(r);
  ob::ScopedState<ob::SE2StateSpace> a(space), b(space);
  a->setXY(x0, y0);
  a->setYaw(t0);
  b->setXY(x1, y1);
  b->setYaw(t1);
  ob::ReedsSheppStateSpace::ReedsSheppPath p = space->reedsShepp(a.get(), b.get());
  for (int i = 0; i < 5; ++i) {
    types[i] = (int)p.type_[i];
    lengths[i] = p.length_[i];
  }
  return p.length() * r;
}

}  // extern "C"

// n+1 evenly spaced points (x, y, yaw) along the space's curve from (x0, y0, t0) to
// (x1, y1, t1); returns the curve's length (the space's distance).
static double interpolate_curve(const ob::StateSpacePtr& space, double x0, double y0, double t0, double x1, double y1, double t1, int n, double* out) {
  ob::ScopedState<ob::SE2StateSpace> a(space), b(space), c(space);
  a->setXY(x0, y0);
  a->setYaw(t0);
  b->setXY(x1, y1);
  b->setYaw(t1);
  for (int i = 0; i <= n; ++i) {
    space->interpolate(a.get(), b.get(), (double)i / n, c.get());
    out[3 * i] = c->getX();
    out[3 * i + 1] = c->getY();
    out[3 * i + 2] = c->getYaw();
  }
  return space->distance(a.get(), b.get());
}

extern "C" {

// OMPL's interpolation along the Reeds-Shepp curve at n+1 evenly spaced points (x, y, yaw).
void snow_rs_interpolate(double x0, double y0, double t0, double x1, double y1, double t1, double r, int n, double* out) {
  interpolate_curve(std::make_shared<ob::ReedsSheppStateSpace>(r), x0, y0, t0, x1, y1, t1, n, out);
}

// OMPL's Dubins curve (forward only) at n+1 evenly spaced points (x, y, yaw); returns its
// length in metres.
double snow_dubins_interpolate(double x0, double y0, double t0, double x1, double y1, double t1, double r, int n, double* out) {
  return interpolate_curve(std::make_shared<ob::DubinsStateSpace>(r, false), x0, y0, t0, x1, y1, t1, n, out);
}

struct SnowCostmap {
  const signed char* data;
  int w, h;
  double res, ox, oy;
  const double* circles;  // (dx, dy) in the body frame
  int n_circles;
  int max_cost;        // a circle centre on a cell with cost >= this is in collision
  int allow_unknown;   // unknown cells: allowed (at unknown_cost) or not
  double unknown_cost;
  double cost_weight;  // state cost = 1 + cost_weight * cost / 100 (per metre)
  double reverse_factor;
  double cusp_penalty;
  inline int cell(double x, double y) const {
    int ix = (int)std::floor((x - ox) / res), iy = (int)std::floor((y - oy) / res);
    if (ix < 0 || iy < 0 || ix >= w || iy >= h) return -2;
    return data[iy * w + ix];
  }
  bool valid(double x, double y, double yaw) const {
    double c = std::cos(yaw), s = std::sin(yaw);
    for (int i = 0; i < n_circles; ++i) {
      double px = x + c * circles[2 * i] - s * circles[2 * i + 1];
      double py = y + s * circles[2 * i] + c * circles[2 * i + 1];
      int v = cell(px, py);
      if (v == -2) return false;
      if (v < 0) {
        if (!allow_unknown) return false;
        continue;
      }
      if (v >= max_cost) return false;
    }
    return true;
  }
  double cost(double x, double y) const {
    int v = cell(x, y);
    double c = v < 0 ? unknown_cost : (double)v;
    return 1.0 + cost_weight * c / 100.0;
  }
};

// Samples states on cheap cells (the road) with probability `bias`, elsewhere uniformly: RRT*
// keeps its dense sampling of the whole space and finds the road early.
class CheapCellSampler : public ob::StateSampler {
 public:
  // every draw from this sampler's own stream, seeded by the plan (OMPL's default SE(2)
  // sampler holds streams of its own, seeded in the order samplers are made in the process)
  CheapCellSampler(const ob::StateSpace* space, const SnowCostmap* m, const std::vector<int>* cells, double bias, unsigned int seed)
      : ob::StateSampler(space), m_(m), cells_(cells), bias_(bias), uniform_(space->allocDefaultStateSampler()),
        bounds_(space->as<ob::SE2StateSpace>()->getBounds()) {
    rng_.setLocalSeed(seed);
  }
  void sampleUniform(ob::State* state) override {
    auto* se = state->as<ob::SE2StateSpace::StateType>();
    if (!cells_->empty() && rng_.uniform01() < bias_) {
      int k = (*cells_)[rng_.uniformInt(0, (int)cells_->size() - 1)];
      se->setX(m_->ox + ((k % m_->w) + rng_.uniform01()) * m_->res);
      se->setY(m_->oy + ((k / m_->w) + rng_.uniform01()) * m_->res);
    } else {
      se->setX(rng_.uniformReal(bounds_.low[0], bounds_.high[0]));
      se->setY(rng_.uniformReal(bounds_.low[1], bounds_.high[1]));
    }
    se->setYaw(rng_.uniformReal(-M_PI, M_PI));
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    uniform_->sampleUniformNear(state, near, distance);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) override {
    uniform_->sampleGaussian(state, mean, stdDev);
  }

 private:
  const SnowCostmap* m_;
  const std::vector<int>* cells_;
  double bias_;
  ob::StateSamplerPtr uniform_;
  ob::RealVectorBounds bounds_;
};

// Cost of a motion: the state costs integrated along the Reeds-Shepp curve (trapezoids every
// half cell), the curve computed once per motion (OMPL's generic integral re-solves it at every
// interpolated state).
class CostmapObjective : public ob::StateCostIntegralObjective {
 public:
  CostmapObjective(const ob::SpaceInformationPtr& si, const SnowCostmap* m, const ob::ReedsSheppStateSpace* rs)
      : ob::StateCostIntegralObjective(si, false), m_(m), rs_(rs) {}
  ob::Cost stateCost(const ob::State* s) const override {
    const auto* se = s->as<ob::SE2StateSpace::StateType>();
    return ob::Cost(m_->cost(se->getX(), se->getY()));
  }
  // reversing costs reverse_factor times more, and each change of direction cusp_penalty (m)
  ob::Cost motionCost(const ob::State* s1, const ob::State* s2) const override {
    ob::ReedsSheppStateSpace::ReedsSheppPath path = rs_->reedsShepp(s1, s2);
    double total_len = path.length();  // in units of the turning radius
    double d = rs_->distance(s1, s2);
    int nd = std::max(1, (int)std::ceil(d / (0.5 * m_->res)));
    ob::State* c = si_->allocState();
    bool first = false;  // the path is computed already
    double total = 0, prev = stateCost(s1).value();
    int cusps = 0, last_sign = 0;
    for (int i = 0; i < 5; ++i) {
      if (std::fabs(path.length_[i]) < 1e-9) continue;
      int sg = path.length_[i] > 0 ? 1 : -1;
      if (last_sign != 0 && sg != last_sign) ++cusps;
      last_sign = sg;
    }
    for (int j = 1; j <= nd; ++j) {
      rs_->interpolate(s1, s2, (double)j / nd, first, path, c);
      double cur = stateCost(c).value();
      // direction of the piece at the middle of this step
      double sm = ((j - 0.5) / nd) * total_len, acc = 0;
      double factor = 1.0;
      for (int i = 0; i < 5; ++i) {
        acc += std::fabs(path.length_[i]);
        if (sm <= acc + 1e-12) {
          if (path.length_[i] < 0) factor = m_->reverse_factor;
          break;
        }
      }
      total += 0.5 * (prev + cur) * (d / nd) * factor;
      prev = cur;
    }
    si_->freeState(c);
    return ob::Cost(total + cusps * m_->cusp_penalty);
  }

 private:
  const SnowCostmap* m_;
  const ob::ReedsSheppStateSpace* rs_;
};

// Motions checked along the Reeds-Shepp curve at the states the path's poses will be: a motion of
// length d is checked at k * sub evenly spaced states, k = ceil(d / step) the poses it gives the
// path (every `step`), sub of them per pose spacing so that checks are half a cell apart or
// closer. (j sub) / (k sub) is j / k exactly in floating point, so each pose of the path is a
// state checked here. OMPL's ReedsSheppMotionValidator checked every half cell, the path's poses
// lay between those checks, and now and then a circle's centre of one was on a lethal cell's
// corner: a path blocked by the planner's own rule as it came out.
class StepMotionValidator : public ob::MotionValidator {
 public:
  StepMotionValidator(ob::SpaceInformation* si, double radius, double step, int sub)
      : ob::MotionValidator(si), rs_(si->getStateSpace()->as<ob::ReedsSheppStateSpace>()), radius_(radius), step_(step), sub_(sub) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    return check(s1, s2, nullptr);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    return check(s1, s2, &last_valid);
  }

 private:
  bool check(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>* last_valid) const {
    // the curve solved once: its length as the space's distance (rho * length) gives the
    // path's pose count exactly
    ob::ReedsSheppStateSpace::ReedsSheppPath path = rs_->reedsShepp(s1, s2);
    int k = std::max(1, (int)std::ceil(radius_ * path.length() / step_));
    int n = k * sub_;
    bool first = false;
    ob::State* c = si_->allocState();
    bool ok = true;
    if (!last_valid) {
      // the end, the middle, then the quarters, ... (as OMPL's validators: a blocked motion is
      // found in a few checks)
      ok = si_->isValid(s2);
      int stride = 1;
      while (stride * 2 < n) stride *= 2;
      for (; ok && stride >= 1; stride /= 2) {
        for (int i = stride; i < n; i += 2 * stride) {
          rs_->interpolate(s1, s2, (double)i / n, first, path, c);
          if (!si_->isValid(c)) {
            ok = false;
            break;
          }
        }
      }
    } else {
      // in order from s1: the last valid state before the first that is not
      int bad = n;
      for (int i = 1; i < n; ++i) {
        rs_->interpolate(s1, s2, (double)i / n, first, path, c);
        if (!si_->isValid(c)) {
          bad = i;
          break;
        }
      }
      ok = bad == n && si_->isValid(s2);
      if (!ok) {
        if (last_valid->first) rs_->interpolate(s1, s2, (double)(bad - 1) / n, first, path, last_valid->first);
        last_valid->second = (double)(bad - 1) / n;
      }
    }
    si_->freeState(c);
    if (ok)
      ++valid_;
    else
      ++invalid_;
    return ok;
  }
  const ob::ReedsSheppStateSpace* rs_;
  double radius_, step_;
  int sub_;
};

// The gear (+1 forwards, -1 backwards, 0 none) of a Reeds-Shepp curve's first or last piece.
static int rs_gear(const ob::ReedsSheppStateSpace::ReedsSheppPath& path, bool last) {
  for (int j = 0; j < 5; ++j) {
    int i = last ? 4 - j : j;
    if (std::fabs(path.length_[i]) > 1e-9) return path.length_[i] > 0 ? 1 : -1;
  }
  return 0;
}

// Which way each state of a path faces. RRT* samples headings at random, so on a long way it may
// string together states that face back along it: the UGV turns round and backs up for tens of
// metres (the reversing cost puts up with what the samples allow). Shortcuts keep each state's
// heading. Here each state but the start and the goal may be turned round (yaw + pi: the
// footprint's circles lie along the body, so a curve between two turned states is the same
// curve driven in the other gear); the choice of the least cost over the whole path (the
// objective's motion costs, and cusp_penalty for each change of gear at a state, which the
// motions' costs leave out) is exact by dynamic programming along the path, every new motion
// checked. Returns whether any state was turned round.
static bool orient_states(og::PathGeometric& p, const ob::SpaceInformationPtr& si, const ob::OptimizationObjective& obj,
                          const ob::ReedsSheppStateSpace* rs, double cusp_penalty) {
  const size_t n = p.getStateCount();
  if (n < 3) return false;
  // the states both ways round
  std::vector<std::array<ob::State*, 2>> st(n);
  for (size_t i = 0; i < n; ++i) {
    st[i][0] = p.getState(i);
    st[i][1] = si->cloneState(p.getState(i));
    auto* se = st[i][1]->as<ob::SE2StateSpace::StateType>();
    se->setYaw(se->getYaw() + M_PI);
    rs->enforceBounds(st[i][1]);
  }
  const double inf = std::numeric_limits<double>::infinity();
  // best[i][f][g]: least cost to state i turned (f) arriving in gear g (0 backwards, 1 forwards,
  // 2 none yet); from[i][f][g]: the (f, g) at i - 1 it came from
  std::vector<std::array<std::array<double, 3>, 2>> best(n);
  std::vector<std::array<std::array<int, 3>, 2>> from(n);
  for (auto& b : best)
    for (auto& r : b) r.fill(inf);
  best[0][0][2] = 0;
  for (size_t i = 0; i + 1 < n; ++i) {
    for (int fb = 0; fb < 2; ++fb) {
      if (fb == 1 && i + 1 == n - 1) continue;  // the goal as it is
      for (int fa = 0; fa < 2; ++fa) {
        bool reached = false;
        for (int g = 0; g < 3; ++g) reached |= best[i][fa][g] < inf;
        if (!reached) continue;
        const ob::State* a = st[i][fa];
        const ob::State* b = st[i + 1][fb];
        // the path's own motions passed already
        if (!(fa == 0 && fb == 0) && !si->checkMotion(a, b)) continue;
        ob::ReedsSheppStateSpace::ReedsSheppPath curve = rs->reedsShepp(a, b);
        int g0 = rs_gear(curve, false), g1 = rs_gear(curve, true);
        double c = obj.motionCost(a, b).value();
        for (int g = 0; g < 3; ++g) {
          if (!(best[i][fa][g] < inf)) continue;
          int gi = g0 == 0 ? -1 : (g0 > 0 ? 1 : 0);
          double cusp = (g < 2 && gi >= 0 && gi != g) ? cusp_penalty : 0.0;
          int ng = g1 == 0 ? g : (g1 > 0 ? 1 : 0);
          double v = best[i][fa][g] + c + cusp;
          if (v < best[i + 1][fb][ng]) {
            best[i + 1][fb][ng] = v;
            from[i + 1][fb][ng] = fa * 3 + g;
          }
        }
      }
    }
  }
  int g = 0;
  for (int k = 1; k < 3; ++k)
    if (best[n - 1][0][k] < best[n - 1][0][g]) g = k;
  bool turned = false;
  if (best[n - 1][0][g] < inf) {
    std::vector<int> flip(n, 0);
    int f = 0;
    for (size_t i = n - 1; i > 0; --i) {
      flip[i] = f;
      int prev = from[i][f][g];
      f = prev / 3;
      g = prev % 3;
    }
    for (size_t i = 1; i + 1 < n; ++i)
      if (flip[i]) {
        si->copyState(p.getState(i), st[i][1]);
        turned = true;
      }
  }
  for (auto& s : st) si->freeState(s[1]);
  return turned;
}

}  // extern "C"

// Shortcut rounds of a plan whose iterations are counted (each ends early once it gains < 1 %).
constexpr int MAX_COUNTED_SHORTCUT_ROUNDS = 12;

// RRT* and its informed variant drawing from a stream seeded by the plan (their own draws:
// goal bias, rewiring's sampling), and the path simplifier likewise.
template <class P>
class Seeded : public P {
 public:
  Seeded(const ob::SpaceInformationPtr& si, unsigned int seed) : P(si) { this->rng_.setLocalSeed(seed); }
};
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, const ob::GoalPtr& goal, const ob::OptimizationObjectivePtr& obj, unsigned int seed)
      : og::PathSimplifier(si, goal, obj) {
    rng_.setLocalSeed(seed);
  }
};

extern "C" {

// Plan from start to goal (x, y, yaw) on the costmap; `out` receives up to cap poses
// (x, y, yaw) every `step` metres along the solution (Reeds-Shepp interpolation). Returns the
// number of poses (0: no exact solution). stats: [solve ms, path length m, path cost, exact (1/0),
// states validity-checked, RRT* iterations]. Every draw comes from streams seeded with `seed`;
// with max_iterations > 0, RRT* stops after that many iterations (time_limit still caps it) and
// the shortcut rounds are counted, not timed: the same request then gives the same path on any
// machine that finishes them within time_limit (the informed variant's sampler excepted).
int snow_plan(const signed char* data, int w, int h, double res, double ox, double oy, const double* circles, int n_circles,
              int max_cost, int allow_unknown, double unknown_cost, double cost_weight, double radius, const double* start,
              const double* goal, double time_limit, double simplify_time, int planner_kind, unsigned int seed, double step,
              int cheap_cost, double cheap_bias, double reverse_factor, double cusp_penalty, unsigned int max_iterations, double* out, int cap,
              double* stats) {
  // once per process, before any of OMPL's random streams exists (plans may run on two
  // threads at once: Planner::replan_in): the streams a plan does not seed itself (the nearest
  // neighbours' pivots, which do not change what a query finds) come from it
  static std::once_flag seeded;
  std::call_once(seeded, [seed] {
    ompl::RNG::setSeed(seed);
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  });
  SnowCostmap m{data, w, h, res, ox, oy, circles, n_circles, max_cost, allow_unknown, unknown_cost, cost_weight, reverse_factor, cusp_penalty};
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(radius);
  ob::RealVectorBounds b(2);
  b.setLow(0, ox);
  b.setHigh(0, ox + w * res);
  b.setLow(1, oy);
  b.setHigh(1, oy + h * res);
  space->setBounds(b);
  std::vector<int> cheap;
  if (cheap_bias > 0) {
    for (int k = 0; k < w * h; ++k)
      if (data[k] >= 0 && data[k] <= cheap_cost) cheap.push_back(k);
  }
  space->setStateSamplerAllocator([&m, &cheap, cheap_bias, seed](const ob::StateSpace* sp) {
    return std::make_shared<CheapCellSampler>(sp, &m, &cheap, cheap_bias, seed);
  });
  og::SimpleSetup ss(space);
  auto si = ss.getSpaceInformation();
  long checks = 0;
  ss.setStateValidityChecker([&m, &checks, &si](const ob::State* s) {
    ++checks;
    const auto* se = s->as<ob::SE2StateSpace::StateType>();
    return si->satisfiesBounds(s) && m.valid(se->getX(), se->getY(), se->getYaw());
  });
  // motions checked at the path's poses and between them, half a cell apart or closer
  si->setStateValidityCheckingResolution(0.5 * res / space->getMaximumExtent());
  si->setMotionValidator(std::make_shared<StepMotionValidator>(si.get(), radius, step, std::max(1, (int)std::ceil(step / (0.5 * res)))));
  ob::ScopedState<ob::SE2StateSpace> s0(space), s1(space);
  s0->setXY(start[0], start[1]);
  s0->setYaw(start[2]);
  s1->setXY(goal[0], goal[1]);
  s1->setYaw(goal[2]);
  ss.setStartAndGoalStates(s0, s1);
  auto obj = std::make_shared<CostmapObjective>(si, &m, space.get());
  ss.setOptimizationObjective(obj);
  std::shared_ptr<og::RRTstar> planner;
  if (planner_kind == 1)
    planner = std::make_shared<Seeded<og::InformedRRTstar>>(si, seed + 1);
  else
    planner = std::make_shared<Seeded<og::RRTstar>>(si, seed + 1);
  ss.setPlanner(planner);
  ss.setup();
  auto t0 = std::chrono::steady_clock::now();
  ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(time_limit);
  if (max_iterations > 0) {
    og::RRTstar* rrt = planner.get();
    ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition([rrt, max_iterations] { return rrt->numIterations() >= max_iterations; }));
  }
  ob::PlannerStatus st = ss.solve(ptc);
  bool exact = st == ob::PlannerStatus::EXACT_SOLUTION;
  int n = 0;
  double len = 0, cost = 0;
  if (exact) {
    og::PathGeometric& p = ss.getSolutionPath();
    if (simplify_time > 0) {
      // cost-aware shortcuts only (SimpleSetup's simplifySolution also removes vertices by
      // validity alone, which cuts across costly off-road)
      SeededSimplifier ps(si, ss.getProblemDefinition()->getGoal(), obj, seed + 2);
      // a shortcut joins two states on the path, mid-motion ones too, with a checked motion;
      // the rest of a motion cut there is not checked again, and its poses (every `step` from
      // the new state) are not the states checked before: the whole path is checked again after
      // each round of shortcuts, and one that does not pass is undone
      auto motions_valid = [&si](const og::PathGeometric& q) {
        for (size_t i = 0; i + 1 < q.getStateCount(); ++i)
          if (!si->checkMotion(q.getState(i), q.getState(i + 1))) return false;
        return true;
      };
      // both rounds of shortcuts share simplify_time (a second round of its own, after
      // orient_states, took up to that much more of a re-plan's latency budget)
      const auto ts = std::chrono::steady_clock::now();
      // a round that takes less than 1 % off the path's cost is the last (a path whose states
      // were turned gave small gains round after round, to the end of the time)
      auto shortcuts = [&] {
        double c0 = p.cost(obj).value();
        // counted rounds when iterations are counted (as many as the time took at most in
        // the planner's tests), else timed
        int rounds = 0;
        while (max_iterations > 0 ? rounds++ < MAX_COUNTED_SHORTCUT_ROUNDS
                                  : std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count() < simplify_time) {
          og::PathGeometric before(p);
          if (!ps.shortcutPath(p, 0, 0, 0.33, 0.005)) break;
          if (!motions_valid(p)) {
            p = before;
            continue;
          }
          double c1 = p.cost(obj).value();
          bool small = c0 - c1 < 0.01 * c0;
          c0 = c1;
          if (small) break;
        }
      };
      shortcuts();
      // states turned to face the way the path goes open new shortcuts
      if (orient_states(p, si, *obj, space.get(), cusp_penalty)) shortcuts();
    }
    len = p.length();
    cost = p.cost(obj).value();
    // dense poses along each Reeds-Shepp piece
    for (size_t i = 0; i + 1 < p.getStateCount() && n < cap; ++i) {
      const ob::State* a = p.getState(i);
      const ob::State* bb = p.getState(i + 1);
      double d = space->distance(a, bb);
      int k = std::max(1, (int)std::ceil(d / step));
      ob::ScopedState<ob::SE2StateSpace> c(space);
      for (int j = (i == 0 ? 0 : 1); j <= k && n < cap; ++j) {
        space->interpolate(a, bb, (double)j / k, c.get());
        out[3 * n] = c->getX();
        out[3 * n + 1] = c->getY();
        out[3 * n + 2] = c->getYaw();
        ++n;
      }
    }
  }
  stats[0] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  stats[1] = len;
  stats[2] = cost;
  stats[3] = exact ? 1 : 0;
  stats[4] = (double)checks;
  stats[5] = (double)planner->numIterations();
  return n;
}

}  // extern "C"
