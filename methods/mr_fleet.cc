#include "methods/mr_fleet.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <fmt/format.h>

#include "core/errors.h"

namespace quadmr {

namespace {
constexpr double kSafety = 0.9, kFacMin = 0.2, kFacMax = 5.0;
constexpr std::int64_t kMaxMacroSteps = 10000000;
// At most N / kAloneShare vehicles a macro step go alone for missing the finest class
// (one alone costs a block of W lanes per stage: beyond that share a smaller H is
// cheaper); a vehicle alone takes at most kMaxAloneSteps steps (accepted and rejected).
constexpr int kAloneShare = 64;
constexpr std::int64_t kMaxAloneSteps = 100000;
constexpr int kMaxLanes = 64;  // the estimate pass's lane buffers

const ItemCoupling& CouplingOf(const BatchedSystem& batch) {
  const ItemCoupling* c = batch.item_coupling();
  if (c == nullptr)
    throw InputError("integrator.name: mr-fleet needs a model of coupled batched items (model = "
                     "swarm): it steps each vehicle at its own rate and reads its neighbours "
                     "from dense output");
  return *c;
}

InnerRkTable PairOf(const std::string& name) {
  const InnerRkTable* t = FindInnerRkTable(name);
  if (t == nullptr || t->implicit || t->embedding_order == 0)
    ThrowUnknownChoice("integrator.table", name, {"bs32", "dp54"});
  return *t;
}

// out = base + h sum_{l < count} coef_l k_l over `size` doubles (a stage state, or y+;
// out may be base).  In chunks that stay in L1, so that every array is read once and out
// written once (a whole-array copy and one pass per coefficient went to memory at N =
// 10^4: 11 % of mr-fleet's run in memmove, issue 34 item 2); the same operations in the
// same order per entry as out = base; out += a_l k_l for l = 0, 1, ...
constexpr int kMaxStages = 16;
void StageSum(std::size_t size, const double* base, double h, const double* coef, int count,
              const std::vector<std::vector<double>>& k, double* out) {
  constexpr std::size_t kChunk = 512;
  double a[kMaxStages];
  const double* kp[kMaxStages];
  int m = 0;
  for (int l = 0; l < count; ++l) {
    const double al = h * coef[l];
    if (al == 0.0) continue;
    a[m] = al;
    kp[m] = k[static_cast<std::size_t>(l)].data();
    ++m;
  }
  for (std::size_t q0 = 0; q0 < size; q0 += kChunk) {
    const std::size_t q1 = std::min(size, q0 + kChunk);
    if (out != base)
      for (std::size_t q = q0; q < q1; ++q) out[q] = base[q];
    for (int i = 0; i < m; ++i) {
      const double ai = a[i];
      const double* ki = kp[i];
      for (std::size_t q = q0; q < q1; ++q) out[q] += ai * ki[q];
    }
  }
}

// Hermite cubic on [0, 1] from (s0, s0') and (s1, s1'), the derivatives scaled by the
// interval h: s(theta) = h00 s0 + h10 h v0 + h01 s1 + h11 h v1.
double Hermite(double theta, double h, double s0, double v0, double s1, double v1) {
  const double u = 1.0 - theta;
  const double h00 = (1.0 + 2.0 * theta) * u * u, h10 = theta * u * u;
  const double h01 = theta * theta * (3.0 - 2.0 * theta), h11 = -theta * theta * u;
  return h00 * s0 + h10 * h * v0 + h01 * s1 + h11 * h * v1;
}
}  // namespace

MrFleet::MrFleet(const OdeSystem<kDynamic>& system, const BatchedSystem& batch,
                 const Partition& partition, const MrFleetOptions& options)
    : Integrator<kDynamic>(system, partition),
      batch_(batch),
      coupling_(CouplingOf(batch)),
      options_(options),
      table_(PairOf(options.table)),
      n_(batch.item_dim()),
      N_(batch.batch_items()),
      W_(batch.lanes()),
      p_(table_.embedding_order + 1) {
  if (W_ > kMaxLanes || table_.stages > kMaxStages)
    throw std::logic_error("mr-fleet: more lanes or stages than its work buffers hold");
  if (partition.is_additive_split())
    throw InputError("partition: mr-fleet takes no additive split (its fast vehicles come from "
                     "their error estimates; use partition = none)");
  if (!std::isfinite(options.rtol) || !(options.rtol > 0))
    throw InputError(fmt::format("integrator.rtol: must be finite and > 0 (got {})", options.rtol));
  if (!std::isfinite(options.atol) || !(options.atol > 0))
    throw InputError(fmt::format("integrator.atol: must be finite and > 0 (got {})", options.atol));
  if (options.max_classes < 1 || options.max_classes > kMrFleetMaxClasses)
    throw InputError(fmt::format("integrator.max_classes: must be a whole number in [1, {}] (got {})",
                                 kMrFleetMaxClasses, options.max_classes));
  if (options.fixed_H && (!std::isfinite(*options.fixed_H) || !(*options.fixed_H > 0)))
    throw InputError("integrator.H: must be finite and > 0");
  if (!options.fixed_classes.empty()) {
    if (static_cast<int>(options.fixed_classes.size()) != N_ || !options.fixed_H)
      throw InputError("mr-fleet: fixed classes need one class per vehicle and a fixed H");
    for (int k : options.fixed_classes)
      if (k < 0 || k >= options.max_classes)
        throw InputError(fmt::format("mr-fleet: a fixed class must be in [0, {}] (got {})",
                                     options.max_classes - 1, k));
  }
  gathered_ = batch.MakeGatheredEvaluator();
  if (!gathered_) throw InputError("integrator.name: mr-fleet needs the model's gathered evaluation (model = swarm)");
  eval_ = batch.MakeBatchedEvaluator(0);
  const std::size_t size = batch.batch_size();
  const int s = table_.stages;
  for (auto* v : {&y_, &y1_, &stage_, &cy_, &cstage_}) v->assign(size, 0.0);
  k_.assign(static_cast<std::size_t>(s), std::vector<double>(size, 0.0));
  ck_.assign(static_cast<std::size_t>(s), std::vector<double>(size, 0.0));
  const auto items = static_cast<std::size_t>(batch.batch_blocks()) * static_cast<std::size_t>(W_);
  err_.assign(items, 0.0);
  err_acc_.assign(items, 0.0);
  class_.assign(static_cast<std::size_t>(N_), 0);
  level_.assign(static_cast<std::size_t>(N_), 0);
  mark_.assign(static_cast<std::size_t>(N_), 0);
  members_.reserve(static_cast<std::size_t>(N_));
  needed_.reserve(static_cast<std::size_t>(N_));
  coupled_.assign(3 * static_cast<std::size_t>(N_), 0.0);
  sub_err_.assign(static_cast<std::size_t>(N_), 0.0);
  // Finest class: 2^(K-1) + 1 nodes of 6 doubles per vehicle (K = 4: 432 bytes).
  node_stride_ = 6 * ((std::size_t{1} << (options.max_classes - 1)) + 1);
  nodes_.assign(node_stride_ * static_cast<std::size_t>(N_), 0.0);
  flat_.setZero(system.dim());
  // Jumps and vehicles alone only under the step control with classes: with a fixed H or
  // max_classes = 1 it stays the plain scheme (the global pair, the tests' fixed classes).
  const bool adaptive_classes = !options.fixed_H && options.max_classes > 1;
  handle_jumps_ = adaptive_classes && static_cast<int>(coupling_.jump_time.size()) == N_;
  alone_cap_ = adaptive_classes ? std::max(1, N_ / kAloneShare) : 0;
  for (double tj : coupling_.jump_time)
    if (std::isfinite(tj)) jumps_.push_back(tj);
  std::sort(jumps_.begin(), jumps_.end());
  land_on_jumps_ = !options.fixed_H && options.max_classes == 1 && !jumps_.empty();
  alone_.reserve(static_cast<std::size_t>(N_));
  alone_steps_.reserve(static_cast<std::size_t>(N_));
}

std::size_t MrFleet::Index(int item, int comp) const {
  return (static_cast<std::size_t>(item / W_) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(comp)) *
             static_cast<std::size_t>(W_) +
         static_cast<std::size_t>(item % W_);
}

void MrFleet::DoReset(double t0, const State& y0) {
  batch_.ToBlocks(y0.data(), y_.data());
  t0_ = t0;
  n_fixed_ = 0;
  k0_valid_ = false;
  items_alone_ = item_steps_alone_ = 0;
  rejected_across_jumps_ = rejected_from_jumps_ = 0;
  step_ends_.clear();
  // The first macro step: 0.1 rtol^(1/p) (bs32 at rtol 1e-6: 1e-3); the controller
  // corrects it within a few steps.
  H_ = options_.fixed_H.value_or(0.1 * std::pow(options_.rtol, 1.0 / p_));
  auto& s = mutable_stats();
  s.item_steps.assign(static_cast<std::size_t>(N_), 0);
  s.class_histogram.assign(static_cast<std::size_t>(options_.max_classes), 0);
}

// Stage j of the trial: z_j = y + H sum_{l<j} A_jl k_l, k_j = f(t + c_j H, z_j) for every
// item; y+ = z_{s-1} (FSAL) or y + H sum b_l k_l; item i's estimate
// e_i = sqrt(1/n sum_c (H sum_l (b_l - bhat_l) k_l,c / (atol + rtol max(|y_c|, |y+_c|)))^2).
void MrFleet::Trial(double t, double H) {
  const int s = table_.stages;
  const std::size_t size = y_.size();
  const ComponentMask all = AllComponents(n_);
  auto& st = mutable_stats();
  auto count = [&] {
    ++st.rhs_calls_slow;
    st.rhs_components_slow += static_cast<std::int64_t>(N_) * n_;
  };
  if (!k0_valid_) {
    eval_->Evaluate(t, y_.data(), all, k_[0].data());
    count();
    k0_valid_ = true;
  }
  for (int j = 1; j < s; ++j) {
    double* z = stage_.data();
    StageSum(size, y_.data(), H, table_.A[static_cast<std::size_t>(j)].data(), j, k_, z);
    eval_->Evaluate(t + table_.c[static_cast<std::size_t>(j)] * H, z, all, k_[static_cast<std::size_t>(j)].data());
    count();
  }
  if (table_.fsal) {
    y1_.swap(stage_);  // the last stage is y+ (stage_ is scratch: no copy)
  } else {
    StageSum(size, y_.data(), H, table_.b.data(), s, k_, y1_.data());
  }
  // The estimates, one pass over the blocks with the lanes innermost (vectorised; the
  // stage loop innermost kept it scalar): per lane e = sum_j d_j k_j (d_j = b_j - bhat_j,
  // the same sum in the same order as before), then H e / w squared and summed over the
  // item's components.
  double d[kMaxStages];
  const double* kp[kMaxStages];
  for (int j = 0; j < s; ++j) {
    d[j] = table_.b[static_cast<std::size_t>(j)] - table_.bhat[static_cast<std::size_t>(j)];
    kp[j] = k_[static_cast<std::size_t>(j)].data();
  }
  const auto W = static_cast<std::size_t>(W_);
  const double atol = options_.atol, rtol = options_.rtol;
  const double* y0 = y_.data();
  const double* y1 = y1_.data();
  double acc[kMaxLanes], e[kMaxLanes];
  for (std::size_t blk = 0; blk < static_cast<std::size_t>(batch_.batch_blocks()); ++blk) {
    for (std::size_t l = 0; l < W; ++l) acc[l] = 0.0;
    for (int c = 0; c < n_; ++c) {
      const std::size_t q0 = (blk * static_cast<std::size_t>(n_) + static_cast<std::size_t>(c)) * W;
      for (std::size_t l = 0; l < W; ++l) e[l] = 0.0;
      for (int j = 0; j < s; ++j) {
        const double dj = d[j];
        const double* kj = kp[j] + q0;
        for (std::size_t l = 0; l < W; ++l) e[l] += dj * kj[l];
      }
      for (std::size_t l = 0; l < W; ++l) {
        const double ee = e[l] * H;
        const double w = atol + rtol * std::max(std::abs(y0[q0 + l]), std::abs(y1[q0 + l]));
        acc[l] += (ee / w) * (ee / w);
      }
    }
    for (std::size_t l = 0; l < W; ++l) err_acc_[blk * W + l] = acc[l];
  }
  for (int i = 0; i < N_; ++i) err_[static_cast<std::size_t>(i)] = std::sqrt(err_acc_[static_cast<std::size_t>(i)] / n_);
}

double MrFleet::Coupled(int j, int a, double t, double H, double tau) const {
  const int m = level_[static_cast<std::size_t>(j)];
  const int cs = coupling_.coupled[static_cast<std::size_t>(a)], cd = coupling_.derivative[static_cast<std::size_t>(a)];
  if (m == 0) {
    const std::size_t is = Index(j, cs), id = Index(j, cd);
    return Hermite((tau - t) / H, H, y_[is], y_[id], y1_[is], y1_[id]);
  }
  const int pieces = 1 << m;
  const double h = H / pieces;
  const double x = (tau - t) / h;
  const int p = std::clamp(static_cast<int>(std::floor(x)), 0, pieces - 1);
  const double* node = nodes_.data() + node_stride_ * static_cast<std::size_t>(j) + 6 * static_cast<std::size_t>(p);
  return Hermite(x - p, h, node[a], node[3 + a], node[6 + a], node[9 + a]);
}

// Class k's items, gathered (lane m = the m-th member), 2^k steps of the pair at H / 2^k,
// each with its own estimate (as the trial's, per substep).  A member whose substeps miss
// the tolerance (an estimate that does not scale as h^p: a set point's jump inside the
// step) moves to class k + 1 and is stepped again there; in the finest class it rejects
// the macro step: false, with its estimate in `e_fail`.
bool MrFleet::Refine(double t, double H, int k, double& e_fail) {
  members_.clear();
  for (int i = 0; i < N_; ++i)
    if (class_[static_cast<std::size_t>(i)] == k) members_.push_back(i);
  const int count = static_cast<int>(members_.size());
  if (count == 0) return true;
  const int blocks = (count + W_ - 1) / W_;
  const std::size_t csize = static_cast<std::size_t>(blocks) * static_cast<std::size_t>(n_) * static_cast<std::size_t>(W_);
  const auto cindex = [&](int m, int c) {
    return (static_cast<std::size_t>(m / W_) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(c)) *
               static_cast<std::size_t>(W_) +
           static_cast<std::size_t>(m % W_);
  };
  // Gather (padding lanes: the first member, finite and never read back).
  for (int m = 0; m < blocks * W_; ++m) {
    const int i = members_[static_cast<std::size_t>(m < count ? m : 0)];
    for (int c = 0; c < n_; ++c) cy_[cindex(m, c)] = y_[Index(i, c)];
  }
  // The neighbours outside the class: read from their dense output.
  ++mark_id_;
  for (int i : members_) mark_[static_cast<std::size_t>(i)] = mark_id_;
  needed_.clear();
  for (int i : members_)
    for (int q = coupling_.start[static_cast<std::size_t>(i)]; q < coupling_.start[static_cast<std::size_t>(i) + 1]; ++q) {
      const int j = coupling_.neighbours[static_cast<std::size_t>(q)];
      if (mark_[static_cast<std::size_t>(j)] == mark_id_) continue;
      mark_[static_cast<std::size_t>(j)] = mark_id_;
      needed_.push_back(j);
    }
  const auto write_node = [&](int m, int node) {
    double* out = nodes_.data() + node_stride_ * static_cast<std::size_t>(members_[static_cast<std::size_t>(m)]) + 6 * static_cast<std::size_t>(node);
    for (int a = 0; a < 3; ++a) {
      out[a] = cy_[cindex(m, coupling_.coupled[static_cast<std::size_t>(a)])];
      out[3 + a] = cy_[cindex(m, coupling_.derivative[static_cast<std::size_t>(a)])];
    }
  };
  for (int m = 0; m < count; ++m) write_node(m, 0);
  const int s = table_.stages, steps = 1 << k;
  const double h = H / steps;
  auto& st = mutable_stats();
  bool k0_from_fsal = false;
  for (int sub = 0; sub < steps; ++sub) {
    const double ts = t + sub * h;
    for (int j = 0; j < s; ++j) {
      if (j == 0 && k0_from_fsal) {
        ck_[0].swap(ck_[static_cast<std::size_t>(s - 1)]);
        continue;
      }
      const double* z = cy_.data();
      if (j > 0) {
        StageSum(csize, cy_.data(), h, table_.A[static_cast<std::size_t>(j)].data(), j, ck_, cstage_.data());
        z = cstage_.data();
      }
      const double tau = ts + table_.c[static_cast<std::size_t>(j)] * h;
      for (int m = 0; m < count; ++m) {
        const auto i = static_cast<std::size_t>(members_[static_cast<std::size_t>(m)]);
        for (int a = 0; a < 3; ++a) coupled_[3 * i + static_cast<std::size_t>(a)] = z[cindex(m, coupling_.coupled[static_cast<std::size_t>(a)])];
      }
      for (int nb : needed_)
        for (int a = 0; a < 3; ++a) coupled_[3 * static_cast<std::size_t>(nb) + static_cast<std::size_t>(a)] = Coupled(nb, a, t, H, tau);
      gathered_->Evaluate(tau, members_.data(), count, z, coupled_.data(), ck_[static_cast<std::size_t>(j)].data());
      ++st.rhs_calls_fast;
      st.rhs_components_fast += static_cast<std::int64_t>(count) * n_;
    }
    // The substep's estimate per member, weights from the old and new values.
    if (sub == 0) std::fill(sub_err_.begin(), sub_err_.begin() + count, 0.0);
    for (int m = 0; m < count; ++m) {
      double acc = 0.0;
      for (int c = 0; c < n_; ++c) {
        const std::size_t q = cindex(m, c);
        double e = 0.0;
        for (int j = 0; j < s; ++j)
          e += (table_.b[static_cast<std::size_t>(j)] - table_.bhat[static_cast<std::size_t>(j)]) * ck_[static_cast<std::size_t>(j)][q];
        e *= h;
        const double y_new = table_.fsal ? cstage_[q] : cy_[q];
        const double w = options_.atol + options_.rtol * std::max(std::abs(cy_[q]), std::abs(y_new));
        acc += (e / w) * (e / w);
      }
      sub_err_[static_cast<std::size_t>(m)] = std::max(sub_err_[static_cast<std::size_t>(m)], std::sqrt(acc / n_));
    }
    if (table_.fsal) {
      std::memcpy(cy_.data(), cstage_.data(), csize * sizeof(double));
    } else {
      StageSum(csize, cy_.data(), h, table_.b.data(), s, ck_, cy_.data());
    }
    k0_from_fsal = table_.fsal;
    for (int m = 0; m < count; ++m) write_node(m, sub + 1);
  }
  // Scatter into the step's result; from now on the class is read from its nodes.  A
  // member that missed the tolerance keeps level 0 (its trial) and goes one class down.
  const bool control = !options_.fixed_H.has_value();
  for (int m = 0; m < count; ++m) {
    const int i = members_[static_cast<std::size_t>(m)];
    const double e = sub_err_[static_cast<std::size_t>(m)];
    if (control && !(e <= 1.0)) {
      if (k + 1 >= options_.max_classes) {
        if (AloneForAccuracy(i)) continue;  // keeps level 0 (its trial) until stepped alone
        e_fail = std::isfinite(e) ? e : 1e10;
        return false;
      }
      class_[static_cast<std::size_t>(i)] = k + 1;
      continue;
    }
    for (int c = 0; c < n_; ++c) y1_[Index(i, c)] = cy_[cindex(m, c)];
    level_[static_cast<std::size_t>(i)] = k;
  }
  return true;
}

bool MrFleet::MacroStep(double t, double H, bool after_reject, double& H_next) {
  Trial(t, H);
  const int K = options_.max_classes;
  const bool fixed = options_.fixed_H.has_value();
  auto& st = mutable_stats();
  double worst = 0.0;
  const double shrink = std::pow(2.0, -p_);  // once, not per vehicle (3 % of a run in pow)
  alone_.clear();
  alone_for_accuracy_ = 0;
  for (int i = 0; i < N_; ++i) {
    int k = 0;
    double e = err_[static_cast<std::size_t>(i)];
    if (fixed) {
      k = options_.fixed_classes.empty() ? 0 : options_.fixed_classes[static_cast<std::size_t>(i)];
    } else if (JumpsInside(i, t, H)) {
      // Its set point jumps inside the step: its estimate measures the jump, not its
      // step; it goes alone (stepped to the jump and on from it) and sets neither the
      // class nor H.
      class_[static_cast<std::size_t>(i)] = -1;
      alone_.push_back(i);
      continue;
    } else {
      while (k < K - 1 && !(e <= 1.0)) {
        e *= shrink;
        ++k;
      }
      if (!(e <= 1.0) && AloneForAccuracy(i)) continue;  // fits no class: alone, if few
      worst = std::max(worst, e);
      if (std::isnan(e)) worst = e;
    }
    class_[static_cast<std::size_t>(i)] = k;
  }
  if (!fixed && !(worst <= 1.0)) {  // more vehicles fit no class than may go alone: a smaller H
    const double fac = std::isfinite(worst) ? kSafety * std::pow(worst, -1.0 / p_) : kFacMin;
    H_next = H * std::clamp(fac, kFacMin, 1.0);
    ++st.steps_slow_rejected;
    ++st.error_test_failures;
    return false;
  }
  // The macro controller on the calm vehicles (class 0); the calmest when none is.
  double e0 = -1.0, e_min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < N_; ++i) {
    const double e = err_[static_cast<std::size_t>(i)];
    const int k = class_[static_cast<std::size_t>(i)];
    if (k >= 0) e_min = std::min(e_min, e);
    if (k == 0) e0 = std::max(e0, e);
    level_[static_cast<std::size_t>(i)] = 0;
  }
  if (e0 < 0.0) e0 = std::isfinite(e_min) ? e_min : 1.0;
  const double fac = e0 > 0.0 ? kSafety * std::pow(e0, -1.0 / p_) : kFacMax;
  H_next = H * std::clamp(fac, kFacMin, after_reject ? 1.0 : kFacMax);
  for (int k = 1; k < K; ++k) {
    double e_fail = 0.0;
    if (!Refine(t, H, k, e_fail)) {  // the finest class missed: a smaller H
      H_next = H * std::clamp(kSafety * std::pow(e_fail, -1.0 / p_), kFacMin, 1.0);
      ++st.steps_slow_rejected;
      ++st.error_test_failures;
      return false;
    }
  }
  // The vehicles alone, last: their neighbours at their final levels (a neighbour alone
  // already stepped: the Hermite cubic from y_ to its new y1_).
  std::int64_t most_alone = 0;
  std::vector<std::int64_t>& alone_steps = alone_steps_;
  alone_steps.assign(alone_.size(), 0);  // capacity N from the constructor: no allocation
  for (std::size_t a = 0; a < alone_.size(); ++a) {
    if (!StepAlone(alone_[a], t, H, alone_steps[a])) {
      H_next = H * kFacMin;
      ++st.steps_slow_rejected;
      ++st.error_test_failures;
      return false;
    }
    most_alone = std::max(most_alone, alone_steps[a]);
  }
  int finest = 0;
  for (int i = 0; i < N_; ++i) {
    const int k = class_[static_cast<std::size_t>(i)];
    if (k < 0) continue;
    finest = std::max(finest, k);
    ++st.class_histogram[static_cast<std::size_t>(k)];
    st.item_steps[static_cast<std::size_t>(i)] += std::int64_t{1} << k;
  }
  for (std::size_t a = 0; a < alone_.size(); ++a) {
    st.item_steps[static_cast<std::size_t>(alone_[a])] += alone_steps[a];
    item_steps_alone_ += alone_steps[a];
    ++items_alone_;
  }
  // FSAL: the trial's last stage is f(t + H, y+) wherever y+ is the trial's; a refined or
  // alone vehicle changed y+, which changes its own f and its neighbours' (they read its
  // position): those are evaluated again at (t + H, y+) (PatchFsal), the rest kept.
  if (table_.fsal) {
    if (finest > 0 || !alone_.empty()) PatchFsal(t + H);
    k_[0].swap(k_[static_cast<std::size_t>(table_.stages - 1)]);
    k0_valid_ = true;
  } else {
    k0_valid_ = false;
  }
  ++st.steps_slow;
  st.steps_fast += std::max(std::int64_t{1} << finest, most_alone);
  return true;
}

// f(t1, y1_) into the trial's last stage k_[s-1] for the vehicles whose y1_ is not the
// trial's (class_ != 0) and their neighbours, gathered into compact blocks (cy_, ck_[0]
// as scratch: ck_ is free between macro steps), positions of everyone read from y1_.
void MrFleet::PatchFsal(double t1) {
  ++mark_id_;
  members_.clear();
  const auto add = [&](int j) {
    if (mark_[static_cast<std::size_t>(j)] == mark_id_) return;
    mark_[static_cast<std::size_t>(j)] = mark_id_;
    members_.push_back(j);
  };
  for (int i = 0; i < N_; ++i) {
    if (class_[static_cast<std::size_t>(i)] == 0) continue;
    add(i);
    for (int q = coupling_.start[static_cast<std::size_t>(i)]; q < coupling_.start[static_cast<std::size_t>(i) + 1]; ++q)
      add(coupling_.neighbours[static_cast<std::size_t>(q)]);
  }
  const int count = static_cast<int>(members_.size());
  if (count == 0) return;
  const int blocks = (count + W_ - 1) / W_;
  const auto W = static_cast<std::size_t>(W_);
  const auto cindex = [&](int m, int c) {
    return (static_cast<std::size_t>(m / W_) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(c)) * W +
           static_cast<std::size_t>(m % W_);
  };
  for (int m = 0; m < blocks * W_; ++m) {
    const int i = members_[static_cast<std::size_t>(m < count ? m : 0)];
    for (int c = 0; c < n_; ++c) cy_[cindex(m, c)] = y1_[Index(i, c)];
  }
  // Positions: the members' and their neighbours' (a neighbour outside the set is
  // unchanged or changed, either way its y1_ is the value at t1).
  for (int m = 0; m < count; ++m) {
    const int i = members_[static_cast<std::size_t>(m)];
    for (int q = coupling_.start[static_cast<std::size_t>(i)] - 1; q < coupling_.start[static_cast<std::size_t>(i) + 1]; ++q) {
      const int j = q < coupling_.start[static_cast<std::size_t>(i)] ? i : coupling_.neighbours[static_cast<std::size_t>(q)];
      for (int a = 0; a < 3; ++a)
        coupled_[3 * static_cast<std::size_t>(j) + static_cast<std::size_t>(a)] = y1_[Index(j, coupling_.coupled[static_cast<std::size_t>(a)])];
    }
  }
  double* f = ck_[0].data();
  gathered_->Evaluate(t1, members_.data(), count, cy_.data(), coupled_.data(), f);
  auto& st = mutable_stats();
  ++st.rhs_calls_fast;
  st.rhs_components_fast += static_cast<std::int64_t>(count) * n_;
  double* last = k_[static_cast<std::size_t>(table_.stages - 1)].data();
  for (int m = 0; m < count; ++m)
    for (int c = 0; c < n_; ++c) last[Index(members_[static_cast<std::size_t>(m)], c)] = f[cindex(m, c)];
}

bool MrFleet::JumpsInside(int i, double t, double H) const {
  if (!handle_jumps_) return false;
  const double tj = coupling_.jump_time[static_cast<std::size_t>(i)];
  return t < tj && tj <= t + H;
}

bool MrFleet::AloneForAccuracy(int i) {
  if (alone_for_accuracy_ >= alone_cap_) return false;
  ++alone_for_accuracy_;
  class_[static_cast<std::size_t>(i)] = -1;
  alone_.push_back(i);
  return true;
}

// Vehicle i in lane 0 of one compact block (the other lanes copies: finite, unread), from
// y_(t) over the segments [t, t_i^-] and [t_i, t + H] when its set point jumps at t_i in
// (t, t + H] (t_i^- = the double below t_i: the last stage of the first segment sees the
// set point before the jump, as the study's reference), else over [t, t + H].  In each
// segment the pair with its own step control (the macro controller's formula per step:
// h+ = h min(5, max(0.2, 0.9 e^(-1/p))), at most h after a rejection, the step clipped
// to the segment's end), FSAL within a segment (not across the jump, where f jumps).
// Neighbours from their dense output at their final levels (Coupled).
bool MrFleet::StepAlone(int i, double t, double H, std::int64_t& substeps) {
  const auto W = static_cast<std::size_t>(W_);
  const std::size_t bsize = static_cast<std::size_t>(n_) * W;
  for (int c = 0; c < n_; ++c)
    for (std::size_t l = 0; l < W; ++l) cy_[static_cast<std::size_t>(c) * W + l] = y_[Index(i, c)];
  const double t_end = t + H;
  std::pair<double, double> segments[2];
  int nseg = 0;
  if (JumpsInside(i, t, H)) {
    const double tj = coupling_.jump_time[static_cast<std::size_t>(i)];
    // Up to just below the jump; when the jump is the next double after t there is
    // nothing before it (an empty segment would set the step size to 0).
    const double before = std::nextafter(tj, -std::numeric_limits<double>::infinity());
    if (before > t) segments[nseg++] = {t, before};
    if (tj < t_end) segments[nseg++] = {tj, t_end};
  } else {
    segments[nseg++] = {t, t_end};
  }
  const int s = table_.stages;
  auto& st = mutable_stats();
  std::int64_t tries = 0;
  substeps = 0;
  double h = H;
  const int* item = &i;
  for (int g = 0; g < nseg; ++g) {
    const auto [a, b] = segments[g];
    double ts = a;
    bool k0 = false, after_reject = false;
    h = std::min(h, b - a);
    while (ts < b) {
      if (++tries > kMaxAloneSteps) return false;
      bool last = false;
      double hh = h;
      if (ts + hh >= b || b - (ts + hh) < 1e-10 * hh) {
        hh = b - ts;
        last = true;
      }
      for (int j = k0 ? 1 : 0; j < s; ++j) {
        const double* z = cy_.data();
        if (j > 0) {
          StageSum(bsize, cy_.data(), hh, table_.A[static_cast<std::size_t>(j)].data(), j, ck_, cstage_.data());
          z = cstage_.data();
        }
        const double cj = table_.c[static_cast<std::size_t>(j)];
        const double tau = (last && cj == 1.0) ? b : std::min(ts + cj * hh, b);
        for (int q = 0; q < 3; ++q)
          coupled_[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(q)] =
              z[static_cast<std::size_t>(coupling_.coupled[static_cast<std::size_t>(q)]) * W];
        for (int qn = coupling_.start[static_cast<std::size_t>(i)]; qn < coupling_.start[static_cast<std::size_t>(i) + 1]; ++qn) {
          const int nb = coupling_.neighbours[static_cast<std::size_t>(qn)];
          for (int q = 0; q < 3; ++q) coupled_[3 * static_cast<std::size_t>(nb) + static_cast<std::size_t>(q)] = Coupled(nb, q, t, H, tau);
        }
        gathered_->Evaluate(tau, item, 1, z, coupled_.data(), ck_[static_cast<std::size_t>(j)].data());
        ++st.rhs_calls_fast;
        st.rhs_components_fast += n_;
      }
      k0 = true;  // ck_[0] = f(ts, y) until a step is accepted
      if (!table_.fsal) StageSum(bsize, cy_.data(), hh, table_.b.data(), s, ck_, cstage_.data());
      double acc = 0.0;
      for (int c = 0; c < n_; ++c) {
        const std::size_t q = static_cast<std::size_t>(c) * W;
        double e = 0.0;
        for (int j = 0; j < s; ++j)
          e += (table_.b[static_cast<std::size_t>(j)] - table_.bhat[static_cast<std::size_t>(j)]) * ck_[static_cast<std::size_t>(j)][q];
        e *= hh;
        const double w = options_.atol + options_.rtol * std::max(std::abs(cy_[q]), std::abs(cstage_[q]));
        acc += (e / w) * (e / w);
      }
      const double e = std::sqrt(acc / n_);
      if (!std::isfinite(e)) return false;
      const double fac = e > 0.0 ? kSafety * std::pow(e, -1.0 / p_) : kFacMax;
      if (e <= 1.0) {
        std::memcpy(cy_.data(), cstage_.data(), bsize * sizeof(double));
        if (table_.fsal) ck_[0].swap(ck_[static_cast<std::size_t>(s - 1)]);
        else k0 = false;
        ts = last ? b : ts + hh;
        ++substeps;
        h = hh * std::clamp(fac, kFacMin, after_reject ? 1.0 : kFacMax);
        if (last) h = std::max(h, hh);  // a step clipped to the end says little of the next
        after_reject = false;
      } else {
        h = hh * std::clamp(fac, kFacMin, 1.0);
        after_reject = true;
      }
    }
  }
  for (int c = 0; c < n_; ++c) y1_[Index(i, c)] = cy_[static_cast<std::size_t>(c) * W];
  level_[static_cast<std::size_t>(i)] = 0;
  return true;
}

// The state after a step: the blocks' quick test, then the model's verdict.
bool MrFleet::CheckAfterStep(double t_prev, double t_next) {
  if (batch_.QuickCheckBlocks(y1_.data())) return true;
  batch_.FromBlocks(y1_.data(), flat_.data());
  std::string reason = system().CheckState(t_next, flat_);
  if (reason.empty()) return true;
  const State bad = flat_;
  batch_.FromBlocks(y_.data(), flat_.data());
  set_point(t_prev, flat_);  // the last good point
  return Fail(t_next, bad, std::move(reason));
}

// A failure at t with the state there (the blocks are the last good point).
bool MrFleet::FailAt(double t, std::string reason) {
  batch_.FromBlocks(y_.data(), flat_.data());
  set_point(t, flat_);
  return Fail(t, flat_, std::move(reason));
}

bool MrFleet::DoAdvanceTo(double tout) {
  if (options_.fixed_H) {  // the grid t0 + n H, as the fixed-step integrators
    const double H = *options_.fixed_H;
    const double steps = (tout - t0_) / H;
    const auto target = static_cast<std::int64_t>(std::llround(steps));
    if (std::abs(steps - static_cast<double>(target)) > 1e-9 * std::max(1.0, steps))
      return Fail(t(), y(), fmt::format("output time {} is not on the macro step grid (H = {})", tout, H));
    double unused = 0.0;
    while (n_fixed_ < target) {
      MacroStep(t0_ + static_cast<double>(n_fixed_) * H, H, false, unused);
      const double t_next = t0_ + static_cast<double>(n_fixed_ + 1) * H;
      if (!CheckAfterStep(t_next - H, t_next)) return false;
      y_.swap(y1_);
      ++n_fixed_;
    }
    batch_.FromBlocks(y_.data(), flat_.data());
    set_point(t0_ + static_cast<double>(n_fixed_) * H, flat_);
    return true;
  }
  double t = this->t();
  while (t < tout) {
    if (mutable_stats().steps_slow + mutable_stats().steps_slow_rejected > kMaxMacroSteps)
      return FailAt(t, fmt::format("mr-fleet: more than {} macro steps before t = {}", kMaxMacroSteps, tout));
    // The step's stop: tout, or (erk-global) the next start time t_i <= tout, reached at
    // t_i^- and continued from t_i (mr_fleet.h).
    double stop = tout, land = tout;
    bool landing = false;
    const auto next_jump = std::upper_bound(jumps_.begin(), jumps_.end(), t);
    if (land_on_jumps_ && next_jump != jumps_.end() && *next_jump <= tout) {
      land = *next_jump;
      landing = true;
      stop = std::nextafter(land, -std::numeric_limits<double>::infinity());
      if (!(stop > t)) {  // t_i is the next double after t: nothing to step
        t = land;
        k0_valid_ = false;
        continue;
      }
    }
    double h = H_;
    bool clipped = false;
    if (t + h >= stop || stop - (t + h) < 1e-10 * h) {
      h = stop - t;
      clipped = true;
    }
    double h_next = h;
    bool after_reject = false;
    while (!MacroStep(t, h, after_reject, h_next)) {
      if (next_jump != jumps_.end() && *next_jump <= t + h) ++rejected_across_jumps_;
      if (next_jump != jumps_.begin() && *(next_jump - 1) == t) ++rejected_from_jumps_;
      if (!(h_next > 1e-14 * std::max(1.0, std::abs(t))))
        return FailAt(t, fmt::format("mr-fleet: macro step {} too small at t = {}", h_next, t));
      h = h_next;
      clipped = false;
      after_reject = true;
    }
    const double t_next = clipped ? land : t + h;
    if (!CheckAfterStep(t, t_next)) return false;
    y_.swap(y1_);
    if (clipped && landing) k0_valid_ = false;  // f jumps at t_i: no FSAL across it
    t = t_next;
    H_ = clipped ? std::max(h_next, H_) : h_next;
    if (options_.record_step_ends) step_ends_.push_back(t);
  }
  batch_.FromBlocks(y_.data(), flat_.data());
  set_point(t, flat_);
  return true;
}

}  // namespace quadmr
