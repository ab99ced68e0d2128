#include "models/swarm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>

#include "core/errors.h"

namespace quadmr {

namespace {
constexpr int kPos = 3;  // x, y, z: the columns a neighbour reaches

// W = ceil(sqrt N), in integers (no rounding of sqrt at perfect squares).
int GridWidth(int n) {
  int w = static_cast<int>(std::sqrt(static_cast<double>(n)));
  while (w * w < n) ++w;
  while (w > 1 && (w - 1) * (w - 1) >= n) --w;
  return w;
}

bool WholeNumber(double v) { return std::isfinite(v) && v == std::round(v); }

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : x_(seed) {}
  // In [0, 1): the top 53 bits, exact in a double.
  double Uniform() { return static_cast<double>(SplitMix64Next(x_) >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t x_;
};

constexpr double kDisturbanceAmplitude = 0.05;                   // m/s^2
constexpr std::array<double, 3> kDisturbanceOmega = {0.7, 1.9, 3.1};  // rad/s
constexpr double kTwoPi = 6.283185307179586;
}  // namespace

// splitmix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators",
// OOPSLA 2014): a 64-bit counter through a fixed mixing function.
std::uint64_t SplitMix64Next(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::string CheckFleetParams(double active, double seed) {
  if (!std::isfinite(active) || active < 0.0 || active > 1.0)
    return fmt::format("params.active: must be in [0, 1] (got {})", active);
  if (!WholeNumber(seed) || seed < 0 || seed >= 0x1.0p53)
    return fmt::format("params.seed: must be a whole number in [0, 2^53) (got {})", seed);
  return {};
}

int FleetActiveCount(double active, int N) {
  const double x = active * N;
  const double whole = std::round(x);
  return static_cast<int>(std::abs(x - whole) <= 1e-9 * std::max(1.0, x) ? whole : std::ceil(x));
}

FleetDraws DrawFleet(int N, int active_count, std::uint64_t seed, double t0, double span) {
  SplitMix64 rng(seed);
  FleetDraws d;
  d.permutation.resize(static_cast<size_t>(N));
  for (int i = 0; i < N; ++i) d.permutation[static_cast<size_t>(i)] = i;
  for (int i = N - 1; i >= 1; --i) {
    const int j = std::min(i, static_cast<int>(rng.Uniform() * (i + 1)));
    std::swap(d.permutation[static_cast<size_t>(i)], d.permutation[static_cast<size_t>(j)]);
  }
  for (int r = 0; r < active_count; ++r) d.start.push_back(t0 + rng.Uniform() * (0.5 * span));
  d.phase.resize(static_cast<size_t>(3) * N);
  for (auto& p : d.phase) p = kTwoPi * rng.Uniform();
  return d;
}

std::string CheckSwarmParams(double N, double K, double k_c, double d) {
  if (!WholeNumber(N) || N < 1 || N > kMaxSwarmVehicles)
    return fmt::format("params.N: must be a whole number in [1, {}] (got {})", kMaxSwarmVehicles, N);
  if (!WholeNumber(K) || K < 0 || std::fmod(K, 2.0) != 0 || K > 2.0 * kMaxSwarmVehicles)
    return fmt::format("params.K: must be an even whole number in [0, {}] (got {})",
                       2 * kMaxSwarmVehicles, K);
  if (!std::isfinite(k_c) || k_c < 0) return fmt::format("params.k_c: must be >= 0 (got {})", k_c);
  if (!std::isfinite(d)) return fmt::format("params.d: must be finite (got {})", d);
  return {};
}

int SwarmGridWidth(int N) { return GridWidth(N); }

std::array<double, 3> SwarmSlotOffset(double d, int width, int i) {
  return {d * (i % width), d * (i / width), 0.0};
}

std::vector<int> RingNeighbours(int i, int n, int K) {
  std::vector<int> mine;
  for (int k = 1; k <= K / 2 && k < n; ++k)
    for (int j : {(i + k) % n, ((i - k) % n + n) % n})
      if (j != i) mine.push_back(j);
  std::sort(mine.begin(), mine.end());
  mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  return mine;
}

std::vector<std::string> SwarmStateNames(int vehicles, SwarmVehicle vehicle) {
  const bool rotors = vehicle == SwarmVehicle::kRotors;
  std::vector<std::string> names;
  names.reserve(static_cast<size_t>(vehicles) * (rotors ? kRotorsDim : kQuadrotorDim));
  for (int i = 0; i < vehicles; ++i) {
    if (rotors)
      for (const auto& s : kRotorsStateNames) names.push_back(fmt::format("{}.{}", s, i));
    else
      for (const auto& s : kQuadrotorStateNames) names.push_back(fmt::format("{}.{}", s, i));
  }
  return names;
}

Swarm::Swarm(const Airframe& af, const CascadeGains& gains, const Reference& reference,
             const SwarmParams& params)
    : airframe_(af),
      gains_(gains),
      reference_(reference),
      params_(params),
      n_(params.vehicle == SwarmVehicle::kRotors ? kRotorsDim : kQuadrotorDim),
      quad_(af, gains, reference),
      rotor_quad_(af, params.rotors, gains, reference) {
  const std::string bad = CheckSwarmParams(params.N, params.K, params.k_c, params.d);
  if (!bad.empty()) throw InputError(bad);
  if (const std::string fleet_bad = CheckFleetParams(params.active, params.seed); !fleet_bad.empty())
    throw InputError(fleet_bad);
  const int width = GridWidth(params.N);
  offsets_.resize(static_cast<size_t>(kPos) * params.N);
  for (int i = 0; i < params.N; ++i) {
    const std::array<double, 3> o = SwarmSlotOffset(params.d, width, i);
    std::copy(o.begin(), o.end(), offsets_.begin() + kPos * i);
  }
  BuildNeighbours();
  BuildFleet();
}

void Swarm::BuildFleet() {
  if (!fleet()) return;
  if (!std::isfinite(params_.span) || !(params_.span > 0.0) || !std::isfinite(params_.t0))
    throw InputError(fmt::format("params.active: the fleet needs the scenario's time span "
                                 "(t0 = {}, span = {})", params_.t0, params_.span));
  const int N = params_.N;
  const int count = FleetActiveCount(params_.active, N);
  const FleetDraws d = DrawFleet(N, count, static_cast<std::uint64_t>(params_.seed), params_.t0,
                                 params_.span);
  start_.assign(static_cast<size_t>(N), std::numeric_limits<double>::infinity());
  for (int r = 0; r < count; ++r)
    start_[static_cast<size_t>(d.permutation[static_cast<size_t>(r)])] = d.start[static_cast<size_t>(r)];
  active_.assign(d.permutation.begin(), d.permutation.begin() + count);
  coupling_.jump_time = start_;  // the set point steps at t_i (mr-fleet lands on it)
  std::sort(active_.begin(), active_.end());
  cos_phase_.resize(d.phase.size());
  sin_phase_.resize(d.phase.size());
  for (size_t k = 0; k < d.phase.size(); ++k) {
    cos_phase_[k] = std::cos(d.phase[k]);
    sin_phase_[k] = std::sin(d.phase[k]);
  }
}

double Swarm::StartTime(int i) const {
  return fleet() ? start_[static_cast<size_t>(i)] : std::numeric_limits<double>::infinity();
}

Reference::Value Swarm::VehicleC(double t, const Reference::Value& c, int i) const {
  if (!fleet()) return c;
  return FleetC(reference_, params_.t0, start_[static_cast<size_t>(i)], t);
}

Reference::Value Swarm::FleetC(const Reference& reference, double t0, double ti, double t) {
  if (t >= ti) return reference.At(t0 + (t - ti));
  return Reference::Value{0.0, 0.0, 0.0, 0.0};
}

Swarm::DisturbanceClock Swarm::ClockAt(double t) {
  DisturbanceClock clock{};
  for (int k = 0; k < 3; ++k) {
    clock.s[k] = std::sin(kDisturbanceOmega[static_cast<size_t>(k)] * t);
    clock.c[k] = std::cos(kDisturbanceOmega[static_cast<size_t>(k)] * t);
  }
  return clock;
}

// 0.05 sum_k sin(w_k t + phi_ik) = 0.05 sum_k (sin(w_k t) cos phi_ik + cos(w_k t) sin phi_ik)
double Swarm::Disturbance(const DisturbanceClock& clock, int i) const {
  if (!fleet()) return 0.0;
  return DisturbanceFrom(clock, &cos_phase_[static_cast<size_t>(3 * i)],
                         &sin_phase_[static_cast<size_t>(3 * i)]);
}

double Swarm::DisturbanceFrom(const DisturbanceClock& clock, const double* cp, const double* sp) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) sum += clock.s[k] * cp[k] + clock.c[k] * sp[k];
  return kDisturbanceAmplitude * sum;
}

void Swarm::BuildNeighbours() {
  const int n = params_.N;
  nbr_start_.assign(1, 0);
  for (int i = 0; i < n; ++i) {
    const std::vector<int> mine = RingNeighbours(i, n, params_.K);
    nbr_.insert(nbr_.end(), mine.begin(), mine.end());
    nbr_start_.push_back(static_cast<int>(nbr_.size()));
  }
  coupling_.start = nbr_start_;
  coupling_.neighbours = nbr_;
  coupling_.coupled = {kX, kY, kZ};
  coupling_.derivative = {kVx, kVy, kVz};
}

std::vector<int> Swarm::Neighbours(int i) const {
  return {nbr_.begin() + nbr_start_[static_cast<size_t>(i)],
          nbr_.begin() + nbr_start_[static_cast<size_t>(i) + 1]};
}

// Column 12 j + c holds vehicle j's own rows of the single-vehicle pattern and, for a
// position column (c < 3), the same rows of every vehicle that has j as neighbour (the
// ring is symmetric: those are j's neighbours).  Slots are then looked up once.
const SparsityPattern& Swarm::Pattern() const {
  std::call_once(pattern_once_, [this] { BuildPattern(); });
  return pattern_;
}

void Swarm::BuildPattern() const {
  const int kN = n_, kBlock = n_ * n_;
  const Eigen::Matrix<bool, kDynamic, kDynamic> own =
      params_.vehicle == SwarmVehicle::kRotors
          ? Eigen::Matrix<bool, kDynamic, kDynamic>(rotor_quad_.JacobianPattern())
          : Eigen::Matrix<bool, kDynamic, kDynamic>(quad_.JacobianPattern());
  const int n = params_.N;
  pattern_ = SparsityPattern{};
  pattern_.n = dim();
  for (int j = 0; j < n; ++j) {
    std::vector<int> rows_from = Neighbours(j);
    rows_from.push_back(j);
    std::sort(rows_from.begin(), rows_from.end());
    for (int c = 0; c < kN; ++c) {
      for (int v : rows_from)
        if (v == j || c < kPos)
          for (int r = 0; r < kN; ++r)
            if (own(r, c)) pattern_.row_index.push_back(kN * v + r);
      pattern_.col_start.push_back(pattern_.nnz());
    }
  }
  own_slots_.assign(static_cast<size_t>(n) * kBlock, -1);
  nbr_slots_.assign(nbr_.size() * kN * kPos, -1);
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < kN; ++r)
      for (int c = 0; c < kN; ++c)
        own_slots_[static_cast<size_t>(kBlock * i + kN * r + c)] = pattern_.Find(kN * i + r, kN * i + c);
    for (int m = nbr_start_[static_cast<size_t>(i)]; m < nbr_start_[static_cast<size_t>(i) + 1]; ++m)
      for (int r = 0; r < kN; ++r)
        for (int c = 0; c < kPos; ++c)
          nbr_slots_[static_cast<size_t>(kN * kPos * m + kPos * r + c)] =
              pattern_.Find(kN * i + r, kN * nbr_[static_cast<size_t>(m)] + c);
  }
}

std::array<double, 3> Swarm::Offset(int i) const {
  const double* o = &offsets_[static_cast<size_t>(kPos * i)];
  return {o[0], o[1], o[2]};
}

Swarm::State Swarm::InitialState() const {
  State y0 = State::Zero(dim());
  const double hover = HoverRotorSpeed(airframe_, params_.rotors);
  for (int i = 0; i < params_.N; ++i)
    InitialVehicleState(fleet(), n_, hover, Offset(i), i, y0.data() + static_cast<Eigen::Index>(n_) * i);
  return y0;
}

// yi holds n zeros on entry.
void Swarm::InitialVehicleState(bool fleet, int n, double hover, const std::array<double, 3>& o,
                                int i, double* yi) {
  if (n == kRotorsDim)
    for (int k = kW1; k < kW1 + 4; ++k) yi[k] = hover;  // rotors at hover
  if (fleet) {  // SPEC 1.8: at the slots, in hover
    yi[kX] = o[0];
    yi[kY] = o[1];
    yi[kZ] = o[2];
    return;
  }
  const double a = std::sin(1.3 * i + 0.7), b = std::cos(2.1 * i + 0.3), c = std::sin(0.37 * i + 1.1);
  yi[kX] = o[0] + 0.5 * a;
  yi[kY] = o[1] + 0.5 * b;
  yi[kZ] = o[2] + 0.2 * c;
  yi[kPhi] = 0.1 * b;
  yi[kTheta] = -0.1 * a;
  yi[kPsi] = 0.2 * c;
}

// s_r,i: VehicleReferenceWith (swarm.h) on this state.
Reference::Value Swarm::VehicleReference(double t, const State& y, int i) const {
  return VehicleReference(VehicleC(t, reference_.At(t), i), y, i);
}

Reference::Value Swarm::VehicleReference(const Reference::Value& c, const State& y, int i) const {
  return VehicleReferenceWith(c, i, [this, &y](int j) { return y.data() + static_cast<Eigen::Index>(n_) * j; });
}

// Vehicle i's components of `which`, through the one vehicle object with vehicle i's
// reference; the vehicle's state and derivative are copied to fixed-size vectors (n
// doubles each way) so that the vehicle's fixed-size code runs unchanged.  A call for
// every component (the single-rate integrators' only call) skips the per-vehicle mask
// extraction and the copy-in of the derivative, which the vehicle overwrites in full.
template <class V>
void Swarm::EvaluateVehicles(const V& vehicle, double t, const State& y, const ComponentSet& which,
                             State& dydt) const {
  using VState = typename V::State;
  constexpr int kN = V::kDim;
  constexpr ComponentMask kAll = AllComponents(kN);
  const Reference::Value c = reference_.At(t);  // c(t) once, not per vehicle
  const bool every = which.count() == dim();
  const bool fleet_on = fleet();
  const DisturbanceClock clock = fleet_on ? ClockAt(t) : DisturbanceClock{};
  VState fi = VState::Zero();
  for (int i = 0; i < params_.N; ++i) {
    const ComponentMask mine = every ? kAll : which.Block(kN * i, kN);
    if (mine == 0) continue;
    const VState yi = y.segment<kN>(kN * i);
    if (mine != kAll) fi = dydt.segment<kN>(kN * i);  // entries outside `mine` stay as they are
    vehicle.EvaluateAt(VehicleReference(fleet_on ? VehicleC(t, c, i) : c, y, i), yi, mine, fi);
    if (fleet_on) {
      const double dist = Disturbance(clock, i);
      for (int s : {kVx, kVy, kVz})
        if (mine & Bit(s)) fi[s] += dist;
    }
    dydt.segment<kN>(kN * i) = fi;
  }
}

void Swarm::Evaluate(double t, const State& y, const ComponentSet& which, State& dydt) const {
  if (params_.vehicle == SwarmVehicle::kRotors)
    EvaluateVehicles(rotor_quad_, t, y, which, dydt);
  else
    EvaluateVehicles(quad_, t, y, which, dydt);
}

template <class V>
void Swarm::JacobianValuesOfVehicles(const V& vehicle, double t, const State& y,
                                     double* values) const {
  using VState = typename V::State;
  constexpr int kN = V::kDim;
  const Reference::Value c = reference_.At(t);
  typename V::Jacobian J;
  for (int i = 0; i < params_.N; ++i) {
    const VState yi = y.segment<kN>(kN * i);
    vehicle.JacobianAt(VehicleReference(VehicleC(t, c, i), y, i), yi, J);
    ScatterVehicleJacobian(i, J.data(), values);
  }
}

void Swarm::EvaluateJacobianValues(double t, const State& y, double* values) const {
  std::fill(values, values + Pattern().nnz(), 0.0);
  if (params_.vehicle == SwarmVehicle::kRotors)
    JacobianValuesOfVehicles(rotor_quad_, t, y, values);
  else
    JacobianValuesOfVehicles(quad_, t, y, values);
}

// One vehicle through the same EvaluateAt / JacobianAt calls as EvaluateVehicles and
// JacobianValuesOfVehicles (every component), on vectors of n doubles held elsewhere.
void Swarm::EvaluateVehicleAt(const Reference::Value& r, const double* yi, double* fi) const {
  if (n_ == kRotorsDim) {
    RotorsState f;
    rotor_quad_.EvaluateAt(r, Eigen::Map<const RotorsState>(yi), AllComponents(kRotorsDim), f);
    Eigen::Map<RotorsState>{fi} = f;
  } else {
    QuadState f;
    quad_.EvaluateAt(r, Eigen::Map<const QuadState>(yi), AllComponents(kQuadrotorDim), f);
    Eigen::Map<QuadState>{fi} = f;
  }
}

void Swarm::VehicleJacobianAt(const Reference::Value& r, const double* yi, double* J) const {
  if (n_ == kRotorsDim) {
    ClosedLoopQuadrotorRotors::Jacobian Ji;
    rotor_quad_.JacobianAt(r, Eigen::Map<const RotorsState>(yi), Ji);
    Eigen::Map<ClosedLoopQuadrotorRotors::Jacobian>{J} = Ji;
  } else {
    QuadJacobian Ji;
    quad_.JacobianAt(r, Eigen::Map<const QuadState>(yi), Ji);
    Eigen::Map<QuadJacobian>{J} = Ji;
  }
}

double Swarm::OwnPositionScale(int i) const {
  return 1.0 + params_.k_c * (nbr_start_[static_cast<size_t>(i) + 1] - nbr_start_[static_cast<size_t>(i)]);
}

// J is column-major n x n (Eigen's default): J(r, c) = J[r + n c].
void Swarm::ScatterVehicleJacobian(int i, const double* J, double* values) const {
  const int kN = n_;
  const int first = nbr_start_[static_cast<size_t>(i)], last = nbr_start_[static_cast<size_t>(i) + 1];
  // Own block: J, its position columns times 1 + k_c |N(i)|.
  const double own_scale = OwnPositionScale(i);
  const int* own = &own_slots_[static_cast<size_t>(kN) * kN * i];
  for (int r = 0; r < kN; ++r)
    for (int c = 0; c < kN; ++c)
      if (own[kN * r + c] >= 0) values[own[kN * r + c]] = (c < kPos ? own_scale : 1.0) * J[r + kN * c];
  // Each neighbour's position columns: -k_c J(:, x..z).
  for (int m = first; m < last; ++m) {
    const int* slots = &nbr_slots_[static_cast<size_t>(kN * kPos) * m];
    for (int r = 0; r < kN; ++r)
      for (int c = 0; c < kPos; ++c)
        if (slots[kPos * r + c] >= 0) values[slots[kPos * r + c]] = -params_.k_c * J[r + kN * c];
  }
}

// The dense forms hold n^2 entries: refused past kMaxDenseVehicles (184 MB of doubles),
// so that a study asking for them at N = 10,000 (115 GB) fails with a message instead
// of exhausting memory.
void Swarm::RequireDenseSize(const char* what) const {
  if (params_.N > kMaxDenseVehicles)
    throw InputError(fmt::format("swarm: the dense {} of {} vehicles ({} x {}) is refused above "
                                 "N = {}; use the sparse Jacobian (linear_solver = klu or gmres)",
                                 what, params_.N, dim(), dim(), kMaxDenseVehicles));
}

void Swarm::EvaluateJacobian(double t, const State& y, Jacobian& jac) const {
  RequireDenseSize("Jacobian");
  const SparsityPattern& pattern = Pattern();
  std::vector<double> values(static_cast<size_t>(pattern.nnz()));
  EvaluateJacobianValues(t, y, values.data());
  jac.setZero(dim(), dim());
  for (int j = 0; j < pattern.n; ++j)
    for (int k = pattern.col_start[static_cast<size_t>(j)]; k < pattern.col_start[static_cast<size_t>(j) + 1]; ++k)
      jac(pattern.row_index[static_cast<size_t>(k)], j) = values[static_cast<size_t>(k)];
}

Eigen::Matrix<bool, kDynamic, kDynamic> Swarm::JacobianPattern() const {
  RequireDenseSize("Jacobian pattern");
  Eigen::Matrix<bool, kDynamic, kDynamic> p =
      Eigen::Matrix<bool, kDynamic, kDynamic>::Constant(dim(), dim(), false);
  const SparsityPattern& pattern = Pattern();
  for (int j = 0; j < pattern.n; ++j)
    for (int k = pattern.col_start[static_cast<size_t>(j)]; k < pattern.col_start[static_cast<size_t>(j) + 1]; ++k)
      p(pattern.row_index[static_cast<size_t>(k)], j) = true;
  return p;
}

std::string Swarm::CheckVehicle(double t, const double* yi) const {
  return n_ == kRotorsDim ? rotor_quad_.CheckState(t, Eigen::Map<const RotorsState>(yi))
                          : CheckQuadrotorState(Eigen::Map<const QuadState>(yi), /*closed_loop=*/true);
}

std::string Swarm::CheckState(double t, const State& y) const {
  for (int i = 0; i < params_.N; ++i) {
    std::string reason = CheckVehicle(t, y.data() + static_cast<Eigen::Index>(n_) * i);
    if (!reason.empty()) return fmt::format("vehicle {}: {}", i, reason);
  }
  return {};
}

SwarmSummary Swarm::Summarise(double t, const State& y) const {
  SwarmSummary s = SummariseVehicles(t, reference_.At(t), y.data(), 0, params_.N);
  s.cx /= params_.N;
  s.cy /= params_.N;
  s.cz /= params_.N;
  return s;
}

SwarmSummary Swarm::SummariseVehicles(double t, const Reference::Value& c_all, const double* y_block,
                                      int first, int last) const {
  SwarmSummary s{0, 0, 0, 0, 0, 0};
  for (int i = first; i < last; ++i)
    AddToSummary(y_block + static_cast<size_t>(n_) * static_cast<size_t>(i - first), Offset(i),
                 VehicleC(t, c_all, i), s);
  return s;
}

void Swarm::AddToSummary(const double* yi, const std::array<double, 3>& o, const Reference::Value& c,
                         SwarmSummary& s) {
  s.cx += yi[kX];
  s.cy += yi[kY];
  s.cz += yi[kZ];
  const double ex = yi[kX] - o[0] - c.x, ey = yi[kY] - o[1] - c.y, ez = yi[kZ] - o[2] - c.z;
  s.formation_error = std::max(s.formation_error, std::sqrt(ex * ex + ey * ey + ez * ez));
  s.max_abs_phi = std::max(s.max_abs_phi, std::abs(yi[kPhi]));
  s.max_abs_theta = std::max(s.max_abs_theta, std::abs(yi[kTheta]));
}

}  // namespace quadmr
