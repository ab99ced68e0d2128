// The swarm's batched path (issue 24; core/batched_system.h): every vehicle's closed loop
// (SPEC 1.1 + 1.2, or 1.6 with rotors) evaluated W = 8 vehicles per block in
// structure-of-arrays form, with sin, cos and tanh from Google Highway's contrib/math.
// Highway compiles the kernels below once per x86 instruction set (SSE2 ... AVX-512, and
// a portable EMU128 fallback) and HWY_DYNAMIC_DISPATCH picks the best the CPU has at
// run time: no -march flag at build time.  Library choice: bench/README.md, "Vector
// maths for the batched swarm".
//
// The arithmetic is that of models/quadrotor.cc and models/quadrotor_rotors.cc,
// operation for operation where the order matters, on vectors of vehicles; it differs
// from the scalar path only through the vector sin, cos, tanh (a few ULP against
// libm's) and the FMA contraction the wider targets allow.  The scalar path stays the
// reference (tests/swarm_batched_test.cc: 1e-13 relative per state).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "models/swarm_batched.cc"
#include <hwy/foreach_target.h>  // NOLINT: re-includes this file once per target

#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "models/swarm_batched_kernel.h"

HWY_BEFORE_NAMESPACE();
namespace quadmr::batched {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::CappedTag<double, kLanes>;
using V = hn::Vec<D>;

constexpr ComponentMask kThrustBits = Bit(kVx) | Bit(kVy) | Bit(kVz);
constexpr ComponentMask kAngleBits = Bit(kPhi) | Bit(kTheta) | Bit(kPsi);
constexpr ComponentMask kBodyBits = AllComponents(kQuadrotorDim);
constexpr ComponentMask kWrenchBits = kThrustBits | Bit(kP) | Bit(kQ) | Bit(kR);
constexpr unsigned kU1 = 1u, kU2 = 2u, kU3 = 4u, kU4 = 8u;

// One lane group: L vehicles (L = Lanes(D) <= W) of one block.
struct Group {
  D d;
  const double* y;  // state 0 of the group; state s at y + s W
  double* f;
  double* rows;     // row 0 of the group; row r at rows + r stride
  std::size_t stride;
  // The fused stage update (a.fused): the group's base, acc, stage (or nullptr).
  const KernelArgs* fuse = nullptr;
  const double* base = nullptr;
  double* acc = nullptr;
  double* stage = nullptr;
  V Y(int s) const { return hn::LoadU(d, y + static_cast<std::size_t>(s) * kLanes); }
  void F(int s, V v) const {
    const std::size_t o = static_cast<std::size_t>(s) * kLanes;
    if (fuse == nullptr) {
      hn::StoreU(v, d, f + o);
      return;
    }
    // acc = (first ? base : acc) + a f,  stage = base + c f
    const V b = hn::LoadU(d, base + o);
    const V av = hn::Set(d, fuse->a_coef) * v;
    hn::StoreU((fuse->first ? b : hn::LoadU(d, acc + o)) + av, d, acc + o);
    if (stage != nullptr) hn::StoreU(b + hn::Set(d, fuse->c_coef) * v, d, stage + o);
  }
  V R(int r) const { return hn::LoadU(d, rows + static_cast<std::size_t>(r) * stride); }
  void W(int r, V v) const { hn::StoreU(v, d, rows + static_cast<std::size_t>(r) * stride); }
};

struct Trig {
  V sphi, cphi, sth, cth, spsi, cpsi, tth;
};

// AttitudeTrig: sin, cos of phi, theta, psi and tan theta = s theta / c theta.
HWY_INLINE Trig TrigOf(const Group& g, bool phi_theta, bool psi) {
  const D d;
  Trig t;
  const V zero = hn::Zero(d);
  t.sphi = t.cphi = t.sth = t.cth = t.spsi = t.cpsi = t.tth = zero;
  if (phi_theta) {
    const V phi = g.Y(kPhi), th = g.Y(kTheta);
    t.sphi = hn::Sin(d, phi);
    t.cphi = hn::Cos(d, phi);
    t.sth = hn::Sin(d, th);
    t.cth = hn::Cos(d, th);
    t.tth = t.sth / t.cth;
  }
  if (psi) {
    const V p = g.Y(kPsi);
    t.spsi = hn::Sin(d, p);
    t.cpsi = hn::Cos(d, p);
  }
  return t;
}

HWY_INLINE Trig HeldTrig(const Group& g) {
  return {g.R(kSphi), g.R(kCphi), g.R(kSth), g.R(kCth), g.R(kSpsi), g.R(kCpsi), g.R(kTth)};
}

// ThrustCommand: u1 = m (g + a_z) / (c phi c theta),  a_z = kp_z (z_r - z) - kd_z vz
HWY_INLINE V ThrustOf(const KernelArgs& a, const Group& g, const Trig& t, int ref) {
  const D d;
  const V a_z = hn::Set(d, a.k.kp_z) * (g.R(ref + 2) - g.Y(kZ)) - hn::Set(d, a.k.kd_z) * g.Y(kVz);
  return hn::Set(d, a.af.m) * (hn::Set(d, a.af.g) + a_z) / (t.cphi * t.cth);
}

// TiltCommands: a_x = kp_xy (x_r - x) - kd_xy vx, a_y likewise,
//   phi_d = A tanh(((a_x s psi - a_y c psi) / g) / A),
//   theta_d = A tanh(((a_x c psi + a_y s psi) / g) / A)
HWY_INLINE void TiltOf(const KernelArgs& a, const Group& g, const Trig& t, int ref, V& phi_d,
                       V& theta_d) {
  const D d;
  const V kp = hn::Set(d, a.k.kp_xy), kd = hn::Set(d, a.k.kd_xy);
  const V a_x = kp * (g.R(ref) - g.Y(kX)) - kd * g.Y(kVx);
  const V a_y = kp * (g.R(ref + 1) - g.Y(kY)) - kd * g.Y(kVy);
  const V A = hn::Set(d, a.k.alpha_max), grav = hn::Set(d, a.af.g);
  phi_d = A * hn::Tanh(d, ((a_x * t.spsi - a_y * t.cpsi) / grav) / A);
  theta_d = A * hn::Tanh(d, ((a_x * t.cpsi + a_y * t.spsi) / grav) / A);
}

// The thrust's share of vx', vy', vz': u1/m times the body z axis.
HWY_INLINE void AccelOf(const KernelArgs& a, const Trig& t, V u1, V& ax, V& ay, V& az) {
  const D d;
  const V tpm = u1 / hn::Set(d, a.af.m);
  ax = tpm * (t.spsi * t.sphi + t.cpsi * t.sth * t.cphi);
  ay = tpm * (t.spsi * t.sth * t.cphi - t.cpsi * t.sphi);
  az = tpm * t.cth * t.cphi;
}

// Eq. (1) with the thrust's share and the torques given (DynamicsWithThrust).
HWY_INLINE void Dynamics(const KernelArgs& a, const Group& g, const Trig& t, V ax, V ay, V az,
                         V u2, V u3, V u4, ComponentMask which) {
  const D d;
  if (which & Bit(kX)) g.F(kX, g.Y(kVx));
  if (which & Bit(kY)) g.F(kY, g.Y(kVy));
  if (which & Bit(kZ)) g.F(kZ, g.Y(kVz));
  const V cd = hn::Set(d, a.af.cd);
  // The fleet's disturbance (SPEC 1.8) after the scalar path's sum: (ax - cd vx) + d_i.
  const auto disturbed = [&](V v) { return a.disturbance ? v + g.R(kDist) : v; };
  if (which & Bit(kVx)) g.F(kVx, disturbed(ax - cd * g.Y(kVx)));
  if (which & Bit(kVy)) g.F(kVy, disturbed(ay - cd * g.Y(kVy)));
  if (which & Bit(kVz)) g.F(kVz, disturbed(az - hn::Set(d, a.af.g) - cd * g.Y(kVz)));
  const V p = g.Y(kP), q = g.Y(kQ), r = g.Y(kR);
  if (which & Bit(kPhi)) g.F(kPhi, p + r * t.cphi * t.tth + q * t.sphi * t.tth);
  if (which & Bit(kTheta)) g.F(kTheta, q * t.cphi - r * t.sphi);
  if (which & Bit(kPsi)) g.F(kPsi, (r * t.cphi + q * t.sphi) / t.cth);
  const Airframe& af = a.af;
  if (which & Bit(kP)) g.F(kP, (u2 + q * r * hn::Set(d, af.Iyy - af.Izz)) / hn::Set(d, af.Ixx));
  if (which & Bit(kQ)) g.F(kQ, (u3 + p * r * hn::Set(d, af.Izz - af.Ixx)) / hn::Set(d, af.Iyy));
  if (which & Bit(kR)) g.F(kR, (u4 + p * q * hn::Set(d, af.Ixx - af.Iyy)) / hn::Set(d, af.Izz));
}

// RateCommands: u2 = k_rate (k_att (phi_d - phi) - p), u3 likewise with theta, q,
//   u4 = k_rate (k_yaw (psi_r - psi) - r)
HWY_INLINE void RatesOf(const KernelArgs& a, const Group& g, int ref, unsigned need, V phi_d,
                        V theta_d, V& u2, V& u3, V& u4) {
  const D d;
  const V kr = hn::Set(d, a.k.k_rate), ka = hn::Set(d, a.k.k_att);
  if (need & kU2) u2 = kr * (ka * (phi_d - g.Y(kPhi)) - g.Y(kP));
  if (need & kU3) u3 = kr * (ka * (theta_d - g.Y(kTheta)) - g.Y(kQ));
  const V psi_r = a.psi_row ? g.R(ref + 3) : hn::Set(d, a.psi_r);
  if (need & kU4) u4 = kr * (hn::Set(d, a.k.k_yaw) * (psi_r - g.Y(kPsi)) - g.Y(kR));
}

// RotorWrench: T_i = kT w_i^2, u1 = sum T_i, u2 = l (T2 - T4), u3 = l (T3 - T1),
//   u4 = kQ (w1^2 - w2^2 + w3^2 - w4^2)
HWY_INLINE void WrenchOf(const KernelArgs& a, const Group& g, V u[4]) {
  const D d;
  const V w1 = g.Y(kW1), w2 = g.Y(kW2), w3 = g.Y(kW3), w4 = g.Y(kW4);
  const V s1 = w1 * w1, s2 = w2 * w2, s3 = w3 * w3, s4 = w4 * w4;
  const V kT = hn::Set(d, a.rp.kT), l = hn::Set(d, a.rp.l);
  const V T1 = kT * s1, T2 = kT * s2, T3 = kT * s3, T4 = kT * s4;
  u[0] = (T1 + T2) + (T3 + T4);
  u[1] = l * (T2 - T4);
  u[2] = l * (T3 - T1);
  u[3] = hn::Set(d, a.rp.kQ) * (s1 - s2 + s3 - s4);
}

// w_i,cmd = clamp(sqrt(max(T_ic, 0) / kT), 0, w_max), T_ic = Mixer_i . (u1, u2, u3, u4)
// over the inputs the row reads (u1, u3, u4 for rotors 1, 3; u1, u2, u4 for 2, 4).
HWY_INLINE V CommandedSpeed(const KernelArgs& a, int i, V u1, V u2, V u3, V u4) {
  const D d;
  const double* m = a.mixer[i];
  const V read = i % 2 == 0 ? hn::Set(d, m[2]) * u3 : hn::Set(d, m[1]) * u2;
  const V T = hn::Set(d, m[0]) * u1 + read + hn::Set(d, m[3]) * u4;
  const V w = hn::Sqrt(hn::Max(T, hn::Zero(d)) / hn::Set(d, a.rp.kT));
  return hn::Min(hn::Max(w, hn::Zero(d)), hn::Set(d, a.rp.w_max));
}

unsigned InputsOfRotors(unsigned rotors) {
  unsigned need = 0;
  if (rotors & 0x5u) need |= kU1 | kU3 | kU4;
  if (rotors & 0xAu) need |= kU1 | kU2 | kU4;
  return need;
}

// The controller's inputs `need` (the held thrust and tilt where a.use says so).
HWY_INLINE void ControlOf(const KernelArgs& a, const Group& g, const Trig& t, int ref, unsigned need,
                          V& u1, V& u2, V& u3, V& u4) {
  const D d;
  if (need & kU1) u1 = a.use.thrust ? g.R(kU1) : ThrustOf(a, g, t, ref);
  V phi_d = hn::Zero(d), theta_d = hn::Zero(d);
  if (need & (kU2 | kU3)) {
    if (a.use.tilt) {
      phi_d = g.R(kPhiD);
      theta_d = g.R(kThetaD);
    } else {
      TiltOf(a, g, t, ref, phi_d, theta_d);
    }
  }
  RatesOf(a, g, ref, need, phi_d, theta_d, u2, u3, u4);
}

template <class Body>
HWY_INLINE void ForEachGroup(const KernelArgs& a, Body body) {
  const D d;
  const std::size_t L = hn::Lanes(d);
  for (int b = 0; b < a.blocks; ++b)
    for (std::size_t j = 0; j < kLanes; j += L) {
      const std::size_t state0 = static_cast<std::size_t>(b) * static_cast<std::size_t>(a.n) * kLanes + j;
      const std::size_t row0 = static_cast<std::size_t>(b) * kLanes + j;
      Group g{d, a.y + state0, a.f ? a.f + state0 : nullptr, a.rows + row0, a.stride};
      if (a.fused) {
        g.fuse = &a;
        g.base = a.base + state0;
        g.acc = a.acc + state0;
        g.stage = a.stage ? a.stage + state0 : nullptr;
      }
      body(g);
    }
}

// Evaluate: the components a.which of every vehicle, reusing the held rows a.use names;
// a.rows' reference rows start at row `ref` (kRefX: this call's; the held ones otherwise).
void EvaluateBlocks(const KernelArgs& a, int ref) {
  const D d;
  const ComponentMask body = a.which & kBodyBits;
  const bool rotor_model = a.n == kRotorsDim;
  const unsigned rotors = rotor_model ? static_cast<unsigned>((a.which >> kW1) & 0xFu) : 0u;
  if (!rotor_model) {
    const unsigned need = InputsNeededBy(body);
    const bool phi_theta = (body & (kThrustBits | kAngleBits)) || (need & kU1);
    const bool psi = (body & (Bit(kVx) | Bit(kVy))) || (need & (kU2 | kU3));
    ForEachGroup(a, [&](const Group& g) {
      const Trig t = a.use.trig ? HeldTrig(g) : TrigOf(g, phi_theta, psi);
      V u1 = hn::Zero(d), u2 = u1, u3 = u1, u4 = u1, ax = u1, ay = u1, az = u1;
      if (need & kU1 && !(a.use.accel && a.use.thrust)) u1 = a.use.thrust ? g.R(kU1) : ThrustOf(a, g, t, ref);
      if (body & kThrustBits) {
        if (a.use.accel && a.use.thrust) {
          ax = g.R(kAccX), ay = g.R(kAccY), az = g.R(kAccZ);
        } else {
          AccelOf(a, t, u1, ax, ay, az);
        }
      }
      ControlOf(a, g, t, ref, need & ~kU1, u1, u2, u3, u4);
      Dynamics(a, g, t, ax, ay, az, u2, u3, u4, body);
    });
    return;
  }
  // 16 states (SPEC 1.6): the body sees the rotors' wrench; a rotor its command's lag.
  const bool body_trig = (body & (kThrustBits | kAngleBits)) != 0;
  const bool need_trig = body_trig || (rotors && !a.use.commands);
  const unsigned need = a.use.commands ? 0u : InputsOfRotors(rotors);
  ForEachGroup(a, [&](const Group& g) {
    const Trig t = a.use.trig ? HeldTrig(g) : TrigOf(g, need_trig, need_trig);
    if (body) {
      V u[4] = {hn::Zero(d), hn::Zero(d), hn::Zero(d), hn::Zero(d)};
      if (body & kWrenchBits) {
        if (a.use.wrench) {
          for (int i = 0; i < 4; ++i) u[i] = g.R(kWr1 + i);
        } else {
          WrenchOf(a, g, u);
        }
      }
      V ax = hn::Zero(d), ay = ax, az = ax;
      if (body & kThrustBits) AccelOf(a, t, u[0], ax, ay, az);
      Dynamics(a, g, t, ax, ay, az, u[1], u[2], u[3], body);
    }
    if (rotors) {
      V wc[4];
      V u1 = hn::Zero(d), u2 = u1, u3 = u1, u4 = u1;
      if (!a.use.commands) ControlOf(a, g, t, ref, need, u1, u2, u3, u4);
      const V tau = hn::Set(d, a.rp.tau_m);
      for (int i = 0; i < 4; ++i)
        if ((rotors >> i) & 1u) {
          wc[i] = a.use.commands ? g.R(kWc1 + i) : CommandedSpeed(a, i, u1, u2, u3, u4);
          g.F(kW1 + i, (wc[i] - g.Y(kW1 + i)) / tau);
        }
    }
  });
}

// Hold: the terms a.use names, from the held state y and the references at row kRefX.
void HoldBlocks(const KernelArgs& a, int ref) {
  const D d;
  const bool rotor_model = a.n == kRotorsDim;
  ForEachGroup(a, [&](const Group& g) {
    const Trig t = TrigOf(g, true, true);
    if (a.use.trig) {
      g.W(kSphi, t.sphi), g.W(kCphi, t.cphi), g.W(kSth, t.sth), g.W(kCth, t.cth);
      g.W(kSpsi, t.spsi), g.W(kCpsi, t.cpsi), g.W(kTth, t.tth);
    }
    V u1 = hn::Zero(d);
    if (a.use.thrust) g.W(kU1, u1 = ThrustOf(a, g, t, ref));
    if (a.use.accel) {
      V ax, ay, az;
      AccelOf(a, t, u1, ax, ay, az);
      g.W(kAccX, ax), g.W(kAccY, ay), g.W(kAccZ, az);
    }
    if (a.use.tilt) {
      V phi_d, theta_d;
      TiltOf(a, g, t, ref, phi_d, theta_d);
      g.W(kPhiD, phi_d), g.W(kThetaD, theta_d);
    }
    if (rotor_model && a.use.wrench) {
      V u[4];
      WrenchOf(a, g, u);
      for (int i = 0; i < 4; ++i) g.W(kWr1 + i, u[i]);
    }
    if (rotor_model && a.use.commands) {
      // The whole controller on the held body (CascadeControl), then the mixer.
      KernelArgs plain = a;
      plain.use = HeldTerms{};
      V c1 = hn::Zero(d), c2 = c1, c3 = c1, c4 = c1;
      ControlOf(plain, g, t, ref, kU1 | kU2 | kU3 | kU4, c1, c2, c3, c4);
      for (int i = 0; i < 4; ++i) g.W(kWc1 + i, CommandedSpeed(a, i, c1, c2, c3, c4));
    }
  });
}

std::int64_t ChosenTarget() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace quadmr::batched
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <algorithm>
#include <bit>
#include <cstdint>
#include <fmt/format.h>

#include "models/swarm.h"
#include "models/swarm_block_kernel.h"

namespace quadmr {
namespace batched {
HWY_EXPORT(EvaluateBlocks);
HWY_EXPORT(HoldBlocks);
HWY_EXPORT(ChosenTarget);
}  // namespace batched

namespace {
using batched::kLanes;

// The fused stage update of core/batched_system.h into the kernel's arguments.
void FuseUpdate(const StageUpdate& u, batched::KernelArgs& a) {
  a.fused = true;
  a.first = u.first;
  a.base = u.base;
  a.acc = u.acc;
  a.stage = u.stage;
  a.a_coef = u.a;
  a.c_coef = u.c;
}

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
bool SameReference(const Reference::Value& a, const Reference::Value& b) {
  return SameBits(a.x, b.x) && SameBits(a.y, b.y) && SameBits(a.z, b.z) && SameBits(a.psi, b.psi);
}
bool Covers(ComponentMask held, ComponentMask needed) { return (held & needed) == needed; }
constexpr ComponentMask kPositionBits = Bit(kX) | Bit(kY) | Bit(kZ);

// Where component s of vehicle i sits in block layout.
std::size_t BlockIndex(int i, int s, int n) {
  return (static_cast<std::size_t>(i / kLanes) * static_cast<std::size_t>(n) + static_cast<std::size_t>(s)) *
             kLanes +
         static_cast<std::size_t>(i % kLanes);
}
}  // namespace

// The held terms of SPEC 1.5, per vehicle, as the scalar held evaluators keep them:
//   trig      phi, theta, psi held
//   thrust    u1: z, vz, phi, theta held            accel (12 states): and psi (trig)
//   tilt      phi_d, theta_d: x, y, vx, vy, psi held
//   wrench    (16 states) w1..w4 held               commands (16): every body state held
// A reference term is reused only while the references are those of Hold: c(t) bitwise
// the one at Hold and every position held (s_r,i reads the neighbours' positions).
class SwarmBatchedEvaluator final : public BatchedEvaluator {
 public:
  SwarmBatchedEvaluator(const Swarm& swarm, ComponentMask held) : swarm_(swarm) {
    const int n = swarm.vehicle_dim();
    const ComponentMask angles = Bit(kPhi) | Bit(kTheta) | Bit(kPsi);
    terms_.trig = Covers(held, angles);
    terms_.thrust = Covers(held, Bit(kZ) | Bit(kVz) | Bit(kPhi) | Bit(kTheta));
    terms_.accel = n == kQuadrotorDim && terms_.thrust && terms_.trig;
    terms_.tilt = Covers(held, Bit(kX) | Bit(kY) | Bit(kVx) | Bit(kVy) | Bit(kPsi));
    terms_.wrench = n == kRotorsDim && Covers(held, Bit(kW1) | Bit(kW2) | Bit(kW3) | Bit(kW4));
    terms_.commands = n == kRotorsDim && Covers(held, AllComponents(kQuadrotorDim));
    positions_held_ = Covers(held, kPositionBits);
    stride_ = static_cast<std::size_t>(swarm.batch_blocks()) * kLanes;
    rows_.assign(static_cast<std::size_t>(kHeldRefX + 4) * stride_, 0.0);
  }
  bool holds_anything() const override {
    return terms_.trig || terms_.thrust || terms_.tilt || terms_.wrench;
  }

  void Evaluate(double t, const double* y, ComponentMask which, double* f) override {
    batched::KernelArgs a = Args(y, f, which);
    const Reference::Value c = swarm_.reference().At(t);
    // A fleet's references are c_i(t): the same as at Hold when t is.
    const bool same_ref = has_hold_ && positions_held_ &&
                          (swarm_.fleet() ? SameBits(t, held_t_) : SameReference(c, held_c_));
    a.psi_r = c.psi;
    Disturb(t, a);
    if (has_hold_) {
      a.use = terms_;
      if (!same_ref) a.use.thrust = a.use.accel = a.use.tilt = a.use.commands = false;
    }
    int ref = kHeldRefX;
    if (!same_ref) {
      ref = batched::kRefX;
      swarm_.BlockReferences(t, c, y, rows_.data() + static_cast<std::size_t>(ref) * stride_, stride_, rel_);
    }
    HWY_DYNAMIC_DISPATCH(batched::EvaluateBlocks)(a, ref);
  }

  void EvaluateUpdate(double t, const double* y, const StageUpdate& u) override {
    batched::KernelArgs a = Args(y, nullptr, AllComponents(swarm_.vehicle_dim()));
    const Reference::Value c = swarm_.reference().At(t);
    a.psi_r = c.psi;
    Disturb(t, a);
    FuseUpdate(u, a);
    swarm_.BlockReferences(t, c, y, rows_.data() + static_cast<std::size_t>(batched::kRefX) * stride_, stride_,
                           rel_);
    HWY_DYNAMIC_DISPATCH(batched::EvaluateBlocks)(a, batched::kRefX);
  }

  void Hold(double t, const double* y) override {
    if (!holds_anything()) return;
    held_c_ = swarm_.reference().At(t);
    held_t_ = t;
    swarm_.BlockReferences(t, held_c_, y, rows_.data() + static_cast<std::size_t>(kHeldRefX) * stride_,
                           stride_, rel_);
    batched::KernelArgs a = Args(y, nullptr, 0);
    a.psi_r = held_c_.psi;
    a.psi_row = swarm_.fleet();
    a.use = terms_;
    HWY_DYNAMIC_DISPATCH(batched::HoldBlocks)(a, kHeldRefX);
    has_hold_ = true;
  }

 private:
  static constexpr int kHeldRefX = batched::kRows;  // the held references, after the rows

  // A fleet (SPEC 1.8): psi_r per vehicle and d_i(t) in row kDist.
  void Disturb(double t, batched::KernelArgs& a) {
    if (!swarm_.fleet()) return;
    a.psi_row = a.disturbance = true;
    swarm_.DisturbanceRow(t, nullptr, swarm_.vehicles(), rows_.data() + batched::kDist * stride_, stride_);
  }

  batched::KernelArgs Args(const double* y, double* f, ComponentMask which) {
    batched::KernelArgs a;
    a.y = y;
    a.f = f;
    a.rows = rows_.data();
    a.stride = stride_;
    a.blocks = swarm_.batch_blocks();
    a.n = swarm_.vehicle_dim();
    a.which = which;
    a.af = swarm_.airframe();
    a.k = swarm_.gains();
    a.rp = swarm_.params().rotors;
    const Eigen::Matrix4d mix = MixerMatrix(a.rp);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) a.mixer[r][c] = mix(r, c);
    return a;
  }

  const Swarm& swarm_;
  batched::HeldTerms terms_;
  bool positions_held_ = false, has_hold_ = false;
  Reference::Value held_c_{};
  double held_t_ = 0.0;
  std::size_t stride_ = 0;
  std::vector<double> rows_;  // batched::Row rows, then the held references
  std::vector<double> rel_;   // BlockReferences' s_j - o_j
};

// s_r,i of VehicleReferenceWith, the same operations in the same order, reading the
// positions from block layout; padding lanes get vehicle 0's.
// Each s_j - o_j is computed once per vehicle (into `rel`, the caller's scratch); the sums
// then are VehicleReferenceWith's operations on the same values, so the references are
// bitwise the scalar path's.
void Swarm::BlockReferences(double t, const Reference::Value& c_all, const double* soa, double* ref_rows,
                            std::size_t stride, std::vector<double>& /*scratch: unused*/) const {
  const bool fleet_on = fleet();
  const int n = n_;
  const int N = params_.N;
  // s_j - o_j straight from the block layout where a sum needs it (the same operations
  // as the former pass that stored it for every vehicle in a 3 stride scratch array and
  // read it back: one write and one read of 24 bytes per vehicle and evaluation less,
  // which at N = 10^5 went to memory; issue 34 item 3).  The neighbours are in the ring
  // (i +- 1 .. K/2), so their blocks are the ones just read.
  const auto rel = [&](std::size_t j, int a) {
    return soa[BlockIndex(static_cast<int>(j), a, n)] - offsets_[3 * j + static_cast<std::size_t>(a)];
  };
  for (int i = 0; i < N; ++i) {
    const double* oi = &offsets_[static_cast<size_t>(3 * i)];
    const auto ii = static_cast<std::size_t>(i);
    const double ri[3] = {rel(ii, 0), rel(ii, 1), rel(ii, 2)};
    double sum[3] = {0, 0, 0};
    for (int m = nbr_start_[static_cast<size_t>(i)]; m < nbr_start_[static_cast<size_t>(i) + 1]; ++m) {
      const auto j = static_cast<std::size_t>(nbr_[static_cast<size_t>(m)]);
      for (int a = 0; a < 3; ++a) sum[a] += rel(j, a) - ri[a];
    }
    const Reference::Value c = fleet_on ? VehicleC(t, c_all, i) : c_all;
    double r[4] = {c.x, c.y, c.z, c.psi};
    r[0] += oi[0] + params_.k_c * sum[0];
    r[1] += oi[1] + params_.k_c * sum[1];
    r[2] += oi[2] + params_.k_c * sum[2];
    for (int a = 0; a < (fleet_on ? 4 : 3); ++a)
      ref_rows[static_cast<std::size_t>(a) * stride + static_cast<std::size_t>(i)] = r[a];
  }
  for (std::size_t i = static_cast<std::size_t>(N); i < stride; ++i)
    for (int a = 0; a < (fleet_on ? 4 : 3); ++a)
      ref_rows[static_cast<std::size_t>(a) * stride + i] = ref_rows[static_cast<std::size_t>(a) * stride];
}

// d_i(t) of items[0 .. count) (items == nullptr: 0 .. count) into row[0 .. count), the
// padding up to stride with lane 0's.
void Swarm::DisturbanceRow(double t, const int* items, int count, double* row, std::size_t stride) const {
  const DisturbanceClock clock = ClockAt(t);
  for (int k = 0; k < count; ++k)
    row[static_cast<std::size_t>(k)] = Disturbance(clock, items ? items[k] : k);
  for (std::size_t k = static_cast<std::size_t>(count); k < stride; ++k) row[k] = row[0];
}

// The gathered evaluation of core/batched_system.h: s_r,i from the given positions
// through VehicleReferenceWith (the scalar path's operations: the same references bit
// for bit), then the block kernel on the compact state, psi_r and d_i per lane.
class SwarmGatheredEvaluator final : public GatheredEvaluator {
 public:
  explicit SwarmGatheredEvaluator(const Swarm& swarm) : swarm_(swarm) {
    stride_ = static_cast<std::size_t>(swarm.batch_blocks()) * kLanes;
    rows_.assign(static_cast<std::size_t>(batched::kRows) * stride_, 0.0);
    const Eigen::Matrix4d mix = MixerMatrix(swarm.params().rotors);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) mixer_[r][c] = mix(r, c);
  }
  void Evaluate(double t, const int* items, int count, const double* y, const double* coupled,
                double* f) override {
    if (count <= 0) return;
    const Reference::Value c = swarm_.reference().At(t);
    const auto blocks = (count + kLanes - 1) / kLanes;
    const std::size_t stride = static_cast<std::size_t>(blocks) * kLanes;
    const auto position_of = [coupled](int j) { return coupled + static_cast<std::size_t>(3 * j); };
    double* ref = rows_.data();
    for (int k = 0; k < count; ++k) {
      const int i = items[k];
      const Reference::Value r = swarm_.VehicleReferenceWith(swarm_.VehicleC(t, c, i), i, position_of);
      const double v[4] = {r.x, r.y, r.z, r.psi};
      for (int a = 0; a < 4; ++a) ref[static_cast<std::size_t>(a) * stride + static_cast<std::size_t>(k)] = v[a];
    }
    for (std::size_t k = static_cast<std::size_t>(count); k < stride; ++k)
      for (int a = 0; a < 4; ++a) ref[static_cast<std::size_t>(a) * stride + k] = ref[static_cast<std::size_t>(a) * stride];
    batched::KernelArgs a;
    a.y = y;
    a.f = f;
    a.rows = rows_.data();
    a.stride = stride;
    a.blocks = blocks;
    a.n = swarm_.vehicle_dim();
    a.which = AllComponents(swarm_.vehicle_dim());
    a.af = swarm_.airframe();
    a.k = swarm_.gains();
    a.rp = swarm_.params().rotors;
    for (int r = 0; r < 4; ++r)
      for (int q = 0; q < 4; ++q) a.mixer[r][q] = mixer_[r][q];
    a.psi_r = c.psi;
    a.psi_row = true;
    a.disturbance = swarm_.fleet();
    if (a.disturbance) swarm_.DisturbanceRow(t, items, count, rows_.data() + batched::kDist * stride, stride);
    HWY_DYNAMIC_DISPATCH(batched::EvaluateBlocks)(a, batched::kRefX);
  }

 private:
  const Swarm& swarm_;
  std::size_t stride_ = 0;
  std::vector<double> rows_;
  double mixer_[4][4] = {};
};

std::unique_ptr<GatheredEvaluator> Swarm::MakeGatheredEvaluator() const {
  return std::make_unique<SwarmGatheredEvaluator>(*this);
}

void Swarm::ToBlocks(const double* flat, double* soa) const {
  const int n = n_;
  const int padded = batch_blocks() * kLanes;
  for (int i = 0; i < padded; ++i) {
    const double* yi = flat + static_cast<std::size_t>(n) * static_cast<std::size_t>(i < params_.N ? i : 0);
    for (int s = 0; s < n; ++s) soa[BlockIndex(i, s, n)] = yi[s];
  }
}

void Swarm::FromBlocks(const double* soa, double* flat) const {
  const int n = n_;
  for (int i = 0; i < params_.N; ++i)
    for (int s = 0; s < n; ++s) flat[static_cast<std::size_t>(n) * static_cast<std::size_t>(i) + static_cast<std::size_t>(s)] = soa[BlockIndex(i, s, n)];
}

std::unique_ptr<BatchedEvaluator> Swarm::MakeBatchedEvaluator(ComponentMask held) const {
  return std::make_unique<SwarmBatchedEvaluator>(*this, held);
}

// CheckState's fast path on every entry (|y| <= 1e8, NaN fails) and the tilt angles
// inside 1.5 rad; anything else goes to CheckState for the verdict.
bool Swarm::QuickCheckBlocks(const double* soa) const {
  return QuickCheckSwarmBlocks(soa, batch_blocks(), n_);
}

bool QuickCheckSwarmBlocks(const double* soa, int blocks, int n) {
  const std::size_t size = static_cast<std::size_t>(blocks) * static_cast<std::size_t>(n) * kLanes;
  bool ok = true;
  for (std::size_t k = 0; k < size; ++k) ok &= std::abs(soa[k]) <= 1e8;
  for (int b = 0; b < blocks; ++b)
    for (int s : {static_cast<int>(kPhi), static_cast<int>(kTheta)})
      for (int l = 0; l < kLanes; ++l)
        ok &= std::abs(soa[(static_cast<std::size_t>(b) * static_cast<std::size_t>(n) + static_cast<std::size_t>(s)) * kLanes + static_cast<std::size_t>(l)]) < 1.5;
  return ok;
}

int Swarm::lanes() const { return kLanes; }

static_assert(kSwarmBlockLanes == kLanes);

SwarmBlockKernel::SwarmBlockKernel(const Airframe& af, const CascadeGains& gains,
                                   const RotorParams& rotors, int n, int vehicles)
    : af_(af), gains_(gains), rotors_(rotors), n_(n), blocks_((vehicles + kLanes - 1) / kLanes),
      stride_(static_cast<std::size_t>(blocks_) * kLanes),
      rows_(static_cast<std::size_t>(batched::kRows) * stride_, 0.0) {}

double* SwarmBlockKernel::reference_row(int a) {
  return rows_.data() + static_cast<std::size_t>(batched::kRefX + a) * stride_;
}

double* SwarmBlockKernel::disturbance_row() { return rows_.data() + batched::kDist * stride_; }

// SwarmBatchedEvaluator::EvaluateUpdate's kernel call.
void SwarmBlockKernel::EvaluateUpdate(const double* y, double psi_r, bool psi_row, bool disturbance,
                                      const StageUpdate& u) {
  batched::KernelArgs a;
  a.y = y;
  a.rows = rows_.data();
  a.stride = stride_;
  a.blocks = blocks_;
  a.n = n_;
  a.which = AllComponents(n_);
  a.af = af_;
  a.k = gains_;
  a.rp = rotors_;
  const Eigen::Matrix4d mix = MixerMatrix(rotors_);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.mixer[r][c] = mix(r, c);
  a.psi_r = psi_r;
  a.psi_row = psi_row;
  a.disturbance = disturbance;
  FuseUpdate(u, a);
  HWY_DYNAMIC_DISPATCH(batched::EvaluateBlocks)(a, batched::kRefX);
}

std::string Swarm::batched_path() const {
  const std::int64_t target = HWY_DYNAMIC_DISPATCH(batched::ChosenTarget)();
  return fmt::format("batched (Highway {}, {} vehicles per block)", hwy::TargetName(target), kLanes);
}

}  // namespace quadmr
#endif  // HWY_ONCE
