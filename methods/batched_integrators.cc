#include "methods/batched_integrators.h"

#include <cstring>
#include <fmt/format.h>

#include "core/errors.h"

namespace quadmr {

namespace {
// The element-wise updates of a step, over whole block-layout arrays: compiled for
// AVX-512, AVX2 and the baseline, the CPU's best chosen at load time (GCC function
// multiversioning; no -march at build time).
#define QUADMR_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

// out = x + a k
QUADMR_VECTOR_CLONES void AddScaled(std::size_t n, const double* x, double a, const double* k,
                                    double* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = x[i] + a * k[i];
}
// out = a + theta (b - a), the interpolated slow value
QUADMR_VECTOR_CLONES void Lerp(std::size_t n, const double* a, double theta, const double* b,
                               double* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = a[i] + theta * (b[i] - a[i]);
}
#undef QUADMR_VECTOR_CLONES

std::vector<std::pair<std::size_t, std::size_t>> Runs(const BatchedSystem& b, ComponentMask mask) {
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  const auto n = static_cast<std::size_t>(b.item_dim()), w = static_cast<std::size_t>(b.lanes());
  for (std::size_t blk = 0; blk < static_cast<std::size_t>(b.batch_blocks()); ++blk)
    for (std::size_t s = 0; s < n; ++s) {
      if (!((mask >> s) & 1u)) continue;
      const std::size_t offset = (blk * n + s) * w;
      if (!runs.empty() && runs.back().first + runs.back().second == offset) runs.back().second += w;
      else runs.emplace_back(offset, w);
    }
  return runs;
}
}  // namespace

BatchedFixedStep::BatchedFixedStep(const OdeSystem<kDynamic>& system, const BatchedSystem& batch,
                                   const Partition& partition, BatchedScheme scheme, double step,
                                   int m, SlowCoupling coupling)
    : Integrator<kDynamic>(system, partition),
      batch_(batch),
      scheme_(scheme),
      coupling_(coupling),
      H_(step),
      h_(step / m),
      m_(m) {
  if (partition.is_additive_split())
    throw InputError("integrator.path: batched runs on a partition of fast states, not on the "
                     "additive split '" + partition.split + "' (use path = scalar)");
  const int n = batch.item_dim();
  all_ = AllComponents(n);
  fast_ = partition.fast.Block(0, n);
  for (int i = 1; i < batch.batch_items(); ++i)
    if (partition.fast.Block(n * i, n) != fast_)
      throw InputError(fmt::format(
          "integrator.path: batched needs the same fast states on every vehicle (vehicle {} "
          "differs from vehicle 0; use path = scalar)", i));
  slow_ = all_ & ~fast_;
  n_fast_ = partition.fast_count();
  n_slow_ = partition.slow_count();
  slow_runs_ = Runs(batch, slow_);
  fast_runs_ = Runs(batch, fast_);
  hold_ = scheme == BatchedScheme::kMultirateEuler && coupling != SlowCoupling::kInterp && slow_ != 0;
  eval_ = batch.MakeBatchedEvaluator(hold_ ? slow_ : 0);
  hold_ = hold_ && eval_->holds_anything();
  const std::size_t size = batch.batch_size();
  for (auto* v : {&cur_, &next_, &k1_, &k2_, &stage_, &held_}) v->assign(size, 0.0);
  flat_.setZero(system.dim());
}

std::string BatchedFixedStep::name() const {
  switch (scheme_) {
    case BatchedScheme::kEuler: return "euler";
    case BatchedScheme::kHeun: return "heun";
    case BatchedScheme::kRk4: return "rk4";
    case BatchedScheme::kMultirateEuler: break;
  }
  switch (coupling_) {
    case SlowCoupling::kBackward: return "mr-euler-backward";
    case SlowCoupling::kForward: return "mr-euler-forward";
    case SlowCoupling::kInterp: return "mr-euler-interp";
  }
  return "mr-euler";
}

void BatchedFixedStep::DoReset(double t0, const State& y0) {
  t0_ = t0;
  n_ = 0;
  has_held_ = false;
  batch_.ToBlocks(y0.data(), cur_.data());
}

// FixedStepIntegrator's loop: the macro grid t0 + n H, the state checked after every step
// (a quick test on the blocks; the model's CheckState when it fails, for the verdict and
// the message), the flat state written at tout only.
bool BatchedFixedStep::DoAdvanceTo(double tout) {
  const double steps = (tout - t0_) / H_;
  const auto target = static_cast<std::int64_t>(std::llround(steps));
  if (std::abs(steps - static_cast<double>(target)) > 1e-9 * std::max(1.0, steps))
    return Fail(t(), y(),
                "output time " + std::to_string(tout) + " is not on the macro step grid (H = " +
                    std::to_string(H_) + ")");
  if (n_ >= target) return true;
  while (n_ < target) {
    Step(t0_ + static_cast<double>(n_) * H_);
    ++n_;
    const double t_next = t0_ + static_cast<double>(n_) * H_;
    if (!batch_.QuickCheckBlocks(next_.data())) {
      batch_.FromBlocks(next_.data(), flat_.data());
      std::string reason = system().CheckState(t_next, flat_);
      if (!reason.empty()) {
        const State bad = flat_;
        batch_.FromBlocks(cur_.data(), flat_.data());
        set_point(t_next - H_, flat_);  // the last good point
        return Fail(t_next, bad, std::move(reason));
      }
    }
    cur_.swap(next_);
  }
  batch_.FromBlocks(cur_.data(), flat_.data());
  set_point(t0_ + static_cast<double>(n_) * H_, flat_);
  return true;
}

void BatchedFixedStep::FullUpdate(double t, const double* y, const StageUpdate& update) {
  eval_->EvaluateUpdate(t, y, update);
  auto& s = mutable_stats();
  ++s.rhs_calls_full;
  s.rhs_components_slow += n_slow_;
  s.rhs_components_fast += n_fast_;
}
void BatchedFixedStep::Slow(double t, const double* y, double* f) {
  if (n_slow_ > 0) eval_->Evaluate(t, y, slow_, f);
  ++mutable_stats().rhs_calls_slow;
  mutable_stats().rhs_components_slow += n_slow_;
}
void BatchedFixedStep::Fast(double t, const double* y, double* f) {
  if (n_fast_ > 0) eval_->Evaluate(t, y, fast_, f);
  ++mutable_stats().rhs_calls_fast;
  mutable_stats().rhs_components_fast += n_fast_;
}

void BatchedFixedStep::Step(double t) {
  const double* y = cur_.data();
  double* out = next_.data();
  switch (scheme_) {
    // The stages with their updates fused into the evaluation (StageUpdate): f never
    // goes to memory.  out accumulates y + sum_i h b_i k_i stage by stage; the sums' order
    // differs from the scalar schemes' y + h (b . k) by rounding only.
    case BatchedScheme::kEuler:  // out = y + h k1
      FullUpdate(t, y, {y, H_, out, true, 0.0, nullptr});
      break;
    case BatchedScheme::kHeun: {  // out = y + h/2 k1 + h/2 k2, stage = y + h k1
      double* s1 = stage_.data();
      FullUpdate(t, y, {y, 0.5 * H_, out, true, H_, s1});
      FullUpdate(t + H_, s1, {y, 0.5 * H_, out, false, 0.0, nullptr});
      break;
    }
    case BatchedScheme::kRk4: {  // out = y + h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4
      const double half = 0.5 * H_, h6 = H_ / 6.0, h3 = H_ / 3.0;
      double* s1 = stage_.data();
      double* s2 = k2_.data();
      FullUpdate(t, y, {y, h6, out, true, half, s1});
      FullUpdate(t + half, s1, {y, h3, out, false, half, s2});
      FullUpdate(t + half, s2, {y, h3, out, false, H_, s1});
      FullUpdate(t + H_, s1, {y, h6, out, false, 0.0, nullptr});
      break;
    }
    case BatchedScheme::kMultirateEuler:
      StepMultirate(t);
      return;  // counts its own steps
  }
  ++mutable_stats().steps_slow;
  ++mutable_stats().steps_fast;
}

// multirate_euler.h's DoStep on block layout: cur_ = [yS(n), yF(n)] stays as it is (the
// interpolation's start), next_ receives [yS(n+1), yF(n, m)], stage_ is the substep
// state w, k1_ = fS and k2_ = fF (their other group's entries stay zero).
void BatchedFixedStep::StepMultirate(double t) {
  const double* y = cur_.data();
  double* out = next_.data();
  double* w = stage_.data();
  if (hold_) HoldSlow(t, y);
  Slow(t, y, k1_.data());
  std::memcpy(w, y, cur_.size() * sizeof(double));
  std::memcpy(out, y, cur_.size() * sizeof(double));
  for (const auto& [o, len] : slow_runs_) AddScaled(len, y + o, H_, k1_.data() + o, out + o);
  if (coupling_ == SlowCoupling::kForward) {
    for (const auto& [o, len] : slow_runs_) std::memcpy(w + o, out + o, len * sizeof(double));
    if (hold_) HoldSlow(t, w);
  }
  for (int k = 0; k < m_; ++k) {
    if (coupling_ == SlowCoupling::kInterp) {
      const double theta = static_cast<double>(k) / m_;
      for (const auto& [o, len] : slow_runs_) Lerp(len, y + o, theta, out + o, w + o);
    }
    Fast(t + k * h_, w, k2_.data());
    for (const auto& [o, len] : fast_runs_) AddScaled(len, w + o, h_, k2_.data() + o, w + o);
  }
  for (const auto& [o, len] : fast_runs_) std::memcpy(out + o, w + o, len * sizeof(double));
  auto& s = mutable_stats();
  ++s.steps_slow;
  s.steps_fast += m_;
}

// Holds the slow states of y unless they are bitwise those held (forward: every step but
// the first after a Reset).
void BatchedFixedStep::HoldSlow(double t, const double* y) {
  bool same = has_held_;
  for (const auto& [o, len] : slow_runs_)
    same = same && std::memcmp(y + o, held_.data() + o, len * sizeof(double)) == 0;
  if (same) return;
  for (const auto& [o, len] : slow_runs_) std::memcpy(held_.data() + o, y + o, len * sizeof(double));
  eval_->Hold(t, y);
  has_held_ = true;
}

}  // namespace quadmr
