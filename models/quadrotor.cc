#include "models/quadrotor.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>

namespace quadmr {

namespace {
constexpr ComponentMask kPositionBits = Bit(kX) | Bit(kY) | Bit(kZ);
constexpr ComponentMask kThrustBits = Bit(kVx) | Bit(kVy) | Bit(kVz);
constexpr ComponentMask kAngleBits = Bit(kPhi) | Bit(kTheta) | Bit(kPsi);

// Bits of `which_inputs` in CascadeControl.
constexpr unsigned kU1 = 1u, kU2 = 2u, kU3 = 4u, kU4 = 8u;

}  // namespace

unsigned InputsNeededBy(ComponentMask which) {
  unsigned need = 0;
  if (which & kThrustBits) need |= kU1;
  if (which & Bit(kP)) need |= kU2;
  if (which & Bit(kQ)) need |= kU3;
  if (which & Bit(kR)) need |= kU4;
  return need;
}

void AttitudeTrig::Fill(const QuadState& y, unsigned angles) {
  // glibc's sincos, one call per angle, as GCC made of the sin/cos pairs this code had
  // before (so the bits are those of every earlier result); written out because the
  // compiler does not fuse the pairs inside these conditions.
  if (angles & kTrigPhi) ::sincos(y[kPhi], &sphi, &cphi);
  if (angles & kTrigTheta) {
    ::sincos(y[kTheta], &stheta, &ctheta);
    ttheta = stheta / ctheta;
  }
  if (angles & kTrigPsi) ::sincos(y[kPsi], &spsi, &cpsi);
}

unsigned TrigAnglesOfDynamics(ComponentMask which) {
  unsigned angles = 0;
  if (which & (Bit(kVx) | Bit(kVy))) angles |= kTrigAll;
  if (which & (Bit(kVz) | Bit(kPhi) | Bit(kPsi))) angles |= kTrigPhi | kTrigTheta;
  if (which & Bit(kTheta)) angles |= kTrigPhi;
  return angles;
}

unsigned TrigAnglesOfInputs(unsigned which_inputs) {
  unsigned angles = 0;
  if (which_inputs & kU1) angles |= kTrigPhi | kTrigTheta;  // 1 / (c phi c theta)
  if (which_inputs & (kU2 | kU3)) angles |= kTrigPsi;       // a_x, a_y rotated by psi
  return angles;
}

// Eq. (1):
//   x' = vx, y' = vy, z' = vz
//   vx' = u1 (s psi s phi + c psi s theta c phi)/m - cd vx
//   vy' = u1 (s psi s theta c phi - c psi s phi)/m - cd vy
//   vz' = u1 c theta c phi / m - g - cd vz
//   phi'   = p + r c phi t theta + q s phi t theta
//   theta' = q c phi - r s phi
//   psi'   = (r c phi + q s phi) / c theta
//   p' = [u2 + q r (Iyy - Izz)]/Ixx,  q' = [u3 + p r (Izz - Ixx)]/Iyy,
//   r' = [u4 + p q (Ixx - Iyy)]/Izz
namespace {
// The thrust's share of vx', vy', vz', u1/m times the body z axis in the world frame:
// it depends on u1 and the angles only, so a held evaluator can keep it (SPEC 1.5).
struct ThrustAcceleration {
  double x = 0.0, y = 0.0, z = 0.0;
};
ThrustAcceleration ThrustAccelerationOf(const Airframe& af, const AttitudeTrig& tr, double u1,
                                        ComponentMask which) {
  ThrustAcceleration a;
  const double thrust_per_mass = u1 / af.m;
  if (which & Bit(kVx)) a.x = thrust_per_mass * (tr.spsi * tr.sphi + tr.cpsi * tr.stheta * tr.cphi);
  if (which & Bit(kVy)) a.y = thrust_per_mass * (tr.spsi * tr.stheta * tr.cphi - tr.cpsi * tr.sphi);
  if (which & Bit(kVz)) a.z = thrust_per_mass * tr.ctheta * tr.cphi;
  return a;
}

// Eq. (1) with the thrust's share given.
void DynamicsWithThrust(const Airframe& af, const QuadState& y, const AttitudeTrig& tr,
                        const ThrustAcceleration& a, const QuadInput& u, ComponentMask which,
                        QuadState& dydt) {
  if (which & kPositionBits) {
    if (which & Bit(kX)) dydt[kX] = y[kVx];
    if (which & Bit(kY)) dydt[kY] = y[kVy];
    if (which & Bit(kZ)) dydt[kZ] = y[kVz];
  }
  if (which & kThrustBits) {
    if (which & Bit(kVx)) dydt[kVx] = a.x - af.cd * y[kVx];
    if (which & Bit(kVy)) dydt[kVy] = a.y - af.cd * y[kVy];
    if (which & Bit(kVz)) dydt[kVz] = a.z - af.g - af.cd * y[kVz];
  }
  const double p = y[kP], q = y[kQ], r = y[kR];
  if (which & kAngleBits) {
    if (which & Bit(kPhi))
      dydt[kPhi] = p + r * tr.cphi * tr.ttheta + q * tr.sphi * tr.ttheta;
    if (which & Bit(kTheta)) dydt[kTheta] = q * tr.cphi - r * tr.sphi;
    if (which & Bit(kPsi)) dydt[kPsi] = (r * tr.cphi + q * tr.sphi) / tr.ctheta;
  }
  if (which & Bit(kP)) dydt[kP] = (u[1] + q * r * (af.Iyy - af.Izz)) / af.Ixx;
  if (which & Bit(kQ)) dydt[kQ] = (u[2] + p * r * (af.Izz - af.Ixx)) / af.Iyy;
  if (which & Bit(kR)) dydt[kR] = (u[3] + p * q * (af.Ixx - af.Iyy)) / af.Izz;
}
}  // namespace

void QuadrotorDynamics(const Airframe& af, const QuadState& y, const AttitudeTrig& tr,
                       const QuadInput& u, ComponentMask which, QuadState& dydt) {
  ThrustAcceleration a;
  if (which & kThrustBits) a = ThrustAccelerationOf(af, tr, u[0], which);
  DynamicsWithThrust(af, y, tr, a, u, which, dydt);
}

void QuadrotorDynamicsJacobians(const Airframe& af, const QuadState& y,
                                const QuadInput& u, QuadJacobian& fy,
                                QuadInputJacobian& fu) {
  const AttitudeTrig tr(y);
  const double sphi = tr.sphi, cphi = tr.cphi, sth = tr.stheta, cth = tr.ctheta;
  const double spsi = tr.spsi, cpsi = tr.cpsi, tth = tr.ttheta;
  const double p = y[kP], q = y[kQ], r = y[kR];
  const double k = u[0] / af.m;
  fy.setZero();
  fu.setZero();
  fy(kX, kVx) = fy(kY, kVy) = fy(kZ, kVz) = 1.0;

  // vx' = k T - cd vx,  T = s psi s phi + c psi s theta c phi
  const double tx = spsi * sphi + cpsi * sth * cphi;
  fy(kVx, kVx) = -af.cd;
  fy(kVx, kPhi) = k * (spsi * cphi - cpsi * sth * sphi);
  fy(kVx, kTheta) = k * cpsi * cth * cphi;
  fy(kVx, kPsi) = k * (cpsi * sphi - spsi * sth * cphi);
  fu(kVx, 0) = tx / af.m;
  // vy' = k Y - cd vy,  Y = s psi s theta c phi - c psi s phi
  const double ty = spsi * sth * cphi - cpsi * sphi;
  fy(kVy, kVy) = -af.cd;
  fy(kVy, kPhi) = k * (-spsi * sth * sphi - cpsi * cphi);
  fy(kVy, kTheta) = k * spsi * cth * cphi;
  fy(kVy, kPsi) = k * (cpsi * sth * cphi + spsi * sphi);
  fu(kVy, 0) = ty / af.m;
  // vz' = k c theta c phi - g - cd vz
  fy(kVz, kVz) = -af.cd;
  fy(kVz, kPhi) = -k * cth * sphi;
  fy(kVz, kTheta) = -k * sth * cphi;
  fu(kVz, 0) = cth * cphi / af.m;

  const double sec2 = 1.0 / (cth * cth);
  fy(kPhi, kPhi) = (q * cphi - r * sphi) * tth;
  fy(kPhi, kTheta) = (r * cphi + q * sphi) * sec2;
  fy(kPhi, kP) = 1.0;
  fy(kPhi, kQ) = sphi * tth;
  fy(kPhi, kR) = cphi * tth;

  fy(kTheta, kPhi) = -q * sphi - r * cphi;
  fy(kTheta, kQ) = cphi;
  fy(kTheta, kR) = -sphi;

  fy(kPsi, kPhi) = (q * cphi - r * sphi) / cth;
  fy(kPsi, kTheta) = (r * cphi + q * sphi) * sth * sec2;
  fy(kPsi, kQ) = sphi / cth;
  fy(kPsi, kR) = cphi / cth;

  fy(kP, kQ) = r * (af.Iyy - af.Izz) / af.Ixx;
  fy(kP, kR) = q * (af.Iyy - af.Izz) / af.Ixx;
  fy(kQ, kP) = r * (af.Izz - af.Ixx) / af.Iyy;
  fy(kQ, kR) = p * (af.Izz - af.Ixx) / af.Iyy;
  fy(kR, kP) = q * (af.Ixx - af.Iyy) / af.Izz;
  fy(kR, kQ) = p * (af.Ixx - af.Iyy) / af.Izz;
  fu(kP, 1) = 1.0 / af.Ixx;
  fu(kQ, 2) = 1.0 / af.Iyy;
  fu(kR, 3) = 1.0 / af.Izz;
}

std::string CheckQuadrotorState(const QuadState& y, bool closed_loop) {
  std::string reason = CheckFiniteAndBounded<12>(y);
  if (!reason.empty()) return reason;
  // Fast path for the usual case: both tilt angles well inside (-pi/2, pi/2).
  if (std::abs(y[kTheta]) < 1.5 && std::abs(y[kPhi]) < 1.5) return {};
  // Eq. (1)'s Euler angles live in |theta| < 90 deg; a step can jump over the thin
  // band where cos theta is tiny, so the test is on the angle, not on the cosine.
  const double limit = std::acos(kSingularCosine);
  if (std::abs(y[kTheta]) >= limit) {
    std::ostringstream os;
    os << "singular attitude: |theta| = " << std::abs(y[kTheta]) << " rad reached the 90 deg"
       << " singularity of eq. (1) (1/cos theta; limit " << limit << " rad)";
    return os.str();
  }
  if (closed_loop && std::abs(y[kPhi]) >= limit) {
    std::ostringstream os;
    os << "singular attitude: |phi| = " << std::abs(y[kPhi]) << " rad reached 90 deg"
       << " (the thrust command divides by cos phi cos theta; limit " << limit << " rad)";
    return os.str();
  }
  return {};
}

Reference::Value Reference::At(double t) const {
  if (kind == Kind::kCircle) {
    const double wt = omega * t;
    return {radius * std::cos(wt), radius * std::sin(wt), z, psi};
  }
  return {x, y, z, psi};
}

// u1 = m (g + a_z) / (c phi c theta),  a_z = kp_z (z_r - z) - kd_z vz
double ThrustCommand(const Airframe& af, const CascadeGains& k, const Reference::Value& ref,
                     const QuadState& y, const AttitudeTrig& tr) {
  const double a_z = k.kp_z * (ref.z - y[kZ]) - k.kd_z * y[kVz];
  return af.m * (af.g + a_z) / (tr.cphi * tr.ctheta);
}

// The tilt commands the controller asks for (bits kU2: phi_d, kU3: theta_d):
//   a_x = kp_xy (x_r - x) - kd_xy vx,  a_y = kp_xy (y_r - y) - kd_xy vy
//   theta_d = A tanh(((a_x c psi + a_y s psi)/g)/A),  phi_d = A tanh(((a_x s psi - a_y c psi)/g)/A)
void TiltCommands(const Airframe& af, const CascadeGains& k, const Reference::Value& ref,
                  const QuadState& y, const AttitudeTrig& tr, unsigned which_inputs,
                  double& phi_d, double& theta_d) {
  const double a_x = k.kp_xy * (ref.x - y[kX]) - k.kd_xy * y[kVx];
  const double a_y = k.kp_xy * (ref.y - y[kY]) - k.kd_xy * y[kVy];
  const double A = k.alpha_max;
  if (which_inputs & kU2) phi_d = A * std::tanh(((a_x * tr.spsi - a_y * tr.cpsi) / af.g) / A);
  if (which_inputs & kU3) theta_d = A * std::tanh(((a_x * tr.cpsi + a_y * tr.spsi) / af.g) / A);
}

// u2 = k_rate (k_att (phi_d - phi) - p),  u3 = k_rate (k_att (theta_d - theta) - q),
// u4 = k_rate (k_yaw (psi_r - psi) - r)
void RateCommands(const CascadeGains& k, const Reference::Value& ref, const QuadState& y,
                  double phi_d, double theta_d, unsigned which_inputs, QuadInput& u) {
  if (which_inputs & kU2) u[1] = k.k_rate * (k.k_att * (phi_d - y[kPhi]) - y[kP]);
  if (which_inputs & kU3) u[2] = k.k_rate * (k.k_att * (theta_d - y[kTheta]) - y[kQ]);
  if (which_inputs & kU4) u[3] = k.k_rate * (k.k_yaw * (ref.psi - y[kPsi]) - y[kR]);
}

// SPEC 1.2:
//   a_x = kp_xy (x_r - x) - kd_xy vx,  a_y likewise,  a_z = kp_z (z_r - z) - kd_z vz
//   u1 = m (g + a_z) / (c phi c theta)
//   theta_d = A tanh(((a_x c psi + a_y s psi)/g)/A),  phi_d = A tanh(((a_x s psi - a_y c psi)/g)/A)
//   p_d = k_att (phi_d - phi), q_d = k_att (theta_d - theta), r_d = k_yaw (psi_r - psi)
//   u2 = k_rate (p_d - p), u3 = k_rate (q_d - q), u4 = k_rate (r_d - r)
// In three pieces (above), which the held-slow evaluator below calls too: each input is
// computed by the same code on both paths.
void CascadeControl(const Airframe& af, const CascadeGains& k, const Reference::Value& ref,
                    const QuadState& y, const AttitudeTrig& tr, unsigned which_inputs,
                    QuadInput& u) {
  if (which_inputs & kU1) u[0] = ThrustCommand(af, k, ref, y, tr);
  double phi_d = 0.0, theta_d = 0.0;
  if (which_inputs & (kU2 | kU3)) TiltCommands(af, k, ref, y, tr, which_inputs, phi_d, theta_d);
  RateCommands(k, ref, y, phi_d, theta_d, which_inputs, u);
}

void CascadeControlJacobian(const Airframe& af, const CascadeGains& k,
                            const Reference::Value& ref, const QuadState& y,
                            Eigen::Matrix<double, 4, 12>& uy) {
  const AttitudeTrig tr(y);
  uy.setZero();
  // u1 = m (g + a_z) / (c phi c theta)
  const double a_z = k.kp_z * (ref.z - y[kZ]) - k.kd_z * y[kVz];
  const double inv_c = 1.0 / (tr.cphi * tr.ctheta);
  uy(0, kZ) = -af.m * k.kp_z * inv_c;
  uy(0, kVz) = -af.m * k.kd_z * inv_c;
  uy(0, kPhi) = af.m * (af.g + a_z) * inv_c * tr.sphi / tr.cphi;
  uy(0, kTheta) = af.m * (af.g + a_z) * inv_c * tr.stheta / tr.ctheta;

  const double a_x = k.kp_xy * (ref.x - y[kX]) - k.kd_xy * y[kVx];
  const double a_y = k.kp_xy * (ref.y - y[kY]) - k.kd_xy * y[kVy];
  const double A = k.alpha_max;
  // phi_d = A tanh(w/A), w = (a_x s psi - a_y c psi)/g;  d phi_d/dw = 1 - tanh^2
  const double th_w = std::tanh(((a_x * tr.spsi - a_y * tr.cpsi) / af.g) / A);
  const double dphi_dw = 1.0 - th_w * th_w;
  // theta_d = A tanh(s/A), s = (a_x c psi + a_y s psi)/g
  const double th_s = std::tanh(((a_x * tr.cpsi + a_y * tr.spsi) / af.g) / A);
  const double dtheta_ds = 1.0 - th_s * th_s;
  const double kk = k.k_rate * k.k_att;

  // u2 = k_rate (k_att (phi_d - phi) - p)
  uy(1, kX) = kk * dphi_dw * (-k.kp_xy * tr.spsi / af.g);
  uy(1, kVx) = kk * dphi_dw * (-k.kd_xy * tr.spsi / af.g);
  uy(1, kY) = kk * dphi_dw * (k.kp_xy * tr.cpsi / af.g);
  uy(1, kVy) = kk * dphi_dw * (k.kd_xy * tr.cpsi / af.g);
  uy(1, kPsi) = kk * dphi_dw * ((a_x * tr.cpsi + a_y * tr.spsi) / af.g);
  uy(1, kPhi) = -kk;
  uy(1, kP) = -k.k_rate;
  // u3 = k_rate (k_att (theta_d - theta) - q)
  uy(2, kX) = kk * dtheta_ds * (-k.kp_xy * tr.cpsi / af.g);
  uy(2, kVx) = kk * dtheta_ds * (-k.kd_xy * tr.cpsi / af.g);
  uy(2, kY) = kk * dtheta_ds * (-k.kp_xy * tr.spsi / af.g);
  uy(2, kVy) = kk * dtheta_ds * (-k.kd_xy * tr.spsi / af.g);
  uy(2, kPsi) = kk * dtheta_ds * ((-a_x * tr.spsi + a_y * tr.cpsi) / af.g);
  uy(2, kTheta) = -kk;
  uy(2, kQ) = -k.k_rate;
  // u4 = k_rate (k_yaw (psi_r - psi) - r)
  uy(3, kPsi) = -k.k_rate * k.k_yaw;
  uy(3, kR) = -k.k_rate;
}

void ClosedLoopQuadrotor::Evaluate(double t, const State& y, const ComponentSet& which_set,
                                   State& dydt) const {
  const ComponentMask which = which_set.low();  // a fixed-size model: one word
  if (!which) return;  // an empty group costs the call (issue 27)
  // The reference is read by the controller only.
  EvaluateAt(InputsNeededBy(which) ? reference_.At(t) : Reference::Value{}, y, which, dydt);
}

// Flattened: eq. (1)'s pieces and the controller's inlined into the one call (the
// calls between them were a tenth of a group evaluation in perf; issue 27).
[[gnu::flatten]] void ClosedLoopQuadrotor::EvaluateAt(const Reference::Value& ref, const QuadState& y,
                                     ComponentMask which, QuadState& dydt) const {
  QuadInput u = QuadInput::Zero();  // only the requested inputs are read
  const unsigned need = InputsNeededBy(which);
  const AttitudeTrig tr(y, TrigAnglesOfDynamics(which) | TrigAnglesOfInputs(need));
  if (need) CascadeControl(airframe_, gains_, ref, y, tr, need, u);
  QuadrotorDynamics(airframe_, y, tr, u, which, dydt);
}

namespace {
bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// SPEC 1.5 on the closed loop: what depends on held states only, computed at Hold.
//   trigonometry   sin, cos of each held angle (tan theta with theta)
//   thrust         u1 (z, vz, phi, theta; and z_r)           when those four are held,
//                  and its share of vx', vy', vz'             when psi is held too
//   tilt           phi_d, theta_d with their tanh             when x, y, vx, vy, psi are held
//                  (a_x, a_y; and x_r, y_r)
// A call computes only the trigonometry of the angles it still reads that are not held
// (issue 27).  A reference term is reused only while the reference at the call's t is
// bitwise the one at Hold (scenario `step`: always; `circle`: z_r yes, x_r and y_r no).
// `paper` holds the trigonometry and the thrust; `rates` all three; `attitude` none (no
// evaluator).
class HeldClosedLoop final : public HeldSlowEvaluator<12> {
 public:
  HeldClosedLoop(const ClosedLoopQuadrotor& sys, ComponentMask held)
      : sys_(sys),
        angles_(((held & Bit(kPhi)) ? kTrigPhi : 0u) | ((held & Bit(kTheta)) ? kTrigTheta : 0u) |
                ((held & Bit(kPsi)) ? kTrigPsi : 0u)),
        thrust_(Covers(held, Bit(kZ) | Bit(kVz) | Bit(kPhi) | Bit(kTheta))),
        accel_held_(thrust_ && angles_ == kTrigAll),
        tilt_(Covers(held, Bit(kX) | Bit(kY) | Bit(kVx) | Bit(kVy) | Bit(kPsi))) {}
  static bool Covers(ComponentMask held, ComponentMask needed) { return (held & needed) == needed; }
  // Only the whole trigonometry counts as worth an evaluator (one angle's pair alone
  // would not pay for the Hold): the partitions with an evaluator stay those of before.
  bool holds_anything() const { return angles_ == kTrigAll || thrust_ || tilt_; }

  void Hold(double t, const QuadState& y) override {
    ref_ = sys_.reference().At(t);
    tr_ = AttitudeTrig(y, angles_);  // thrust needs phi, theta held; tilt psi
    if (thrust_) u1_ = ThrustCommand(sys_.airframe(), sys_.gains(), ref_, y, tr_);
    if (accel_held_) accel_ = ThrustAccelerationOf(sys_.airframe(), tr_, u1_, kThrustBits);
    if (tilt_) TiltCommands(sys_.airframe(), sys_.gains(), ref_, y, tr_, kU2 | kU3, phi_d_, theta_d_);
  }

  // ClosedLoopQuadrotor::Evaluate with the held terms reused (flattened as EvaluateAt).
  [[gnu::flatten]] void Evaluate(double t, const QuadState& y, const ComponentSet& which_set,
                                 QuadState& dydt) const override {
    const ComponentMask which = which_set.low();
    if (!which) return;
    QuadInput u = QuadInput::Zero();  // only the requested inputs are read
    ThrustAcceleration a;
    const unsigned need = InputsNeededBy(which);
    if (!need) {  // positions, angles: eq. (1) with the held trigonometry
      AttitudeTrig tr = tr_;
      tr.Fill(y, TrigAnglesOfDynamics(which) & ~angles_);
      DynamicsWithThrust(sys_.airframe(), y, tr, a, u, which, dydt);
      return;
    }
    const Airframe& af = sys_.airframe();
    const CascadeGains& k = sys_.gains();
    const Reference::Value ref = sys_.reference().At(t);
    const bool same_u1 = thrust_ && SameBits(ref.z, ref_.z);
    const bool same_accel = same_u1 && accel_held_;
    const bool same_tilt = tilt_ && SameBits(ref.x, ref_.x) && SameBits(ref.y, ref_.y);
    // The angles this call still reads: eq. (1)'s (the thrust's share of vx', vy', vz'
    // held or not) and the controller's inputs that are not held.
    unsigned angles = TrigAnglesOfDynamics(same_accel ? which & ~kThrustBits : which);
    if ((need & kU1) && !same_u1) angles |= TrigAnglesOfInputs(kU1);
    if ((need & (kU2 | kU3)) && !same_tilt) angles |= TrigAnglesOfInputs(kU2 | kU3);
    AttitudeTrig tr = tr_;
    tr.Fill(y, angles & ~angles_);
    if (need & kU1) {
      u[0] = same_u1 ? u1_ : ThrustCommand(af, k, ref, y, tr);
      a = same_accel ? accel_ : ThrustAccelerationOf(af, tr, u[0], which);
    }
    double phi_d = 0.0, theta_d = 0.0;
    if (need & (kU2 | kU3)) {
      if (same_tilt) {
        phi_d = phi_d_;
        theta_d = theta_d_;
      } else {
        TiltCommands(af, k, ref, y, tr, need, phi_d, theta_d);
      }
    }
    RateCommands(k, ref, y, phi_d, theta_d, need, u);
    DynamicsWithThrust(af, y, tr, a, u, which, dydt);
  }

 private:
  const ClosedLoopQuadrotor& sys_;
  unsigned angles_;  // kTrig* bits of the held angles
  bool thrust_, accel_held_, tilt_;
  Reference::Value ref_{};
  AttitudeTrig tr_{QuadState::Zero(), 0u};
  double u1_ = 0.0, phi_d_ = 0.0, theta_d_ = 0.0;
  ThrustAcceleration accel_;  // with accel_held_: u1/m times the body z axis
};
}  // namespace

std::unique_ptr<HeldSlowEvaluator<12>> ClosedLoopQuadrotor::MakeHeldSlowEvaluator(
    const ComponentSet& held) const {
  auto e = std::make_unique<HeldClosedLoop>(*this, held.low());
  if (!e->holds_anything()) return nullptr;
  return e;
}

QuadInput ClosedLoopQuadrotor::Control(double t, const State& y) const {
  QuadInput u = QuadInput::Zero();  // only the requested inputs are read
  CascadeControl(airframe_, gains_, reference_.At(t), y, AttitudeTrig(y), kU1 | kU2 | kU3 | kU4, u);
  return u;
}

void ClosedLoopQuadrotor::EvaluateJacobian(double t, const State& y, Jacobian& jac) const {
  JacobianAt(reference_.At(t), y, jac);
}

void ClosedLoopQuadrotor::JacobianAt(const Reference::Value& ref, const QuadState& y,
                                     QuadJacobian& jac) const {
  QuadInput u = QuadInput::Zero();  // only the requested inputs are read
  CascadeControl(airframe_, gains_, ref, y, AttitudeTrig(y), kU1 | kU2 | kU3 | kU4, u);
  QuadJacobian fy;
  QuadInputJacobian fu;
  QuadrotorDynamicsJacobians(airframe_, y, u, fy, fu);
  Eigen::Matrix<double, 4, 12> uy;
  CascadeControlJacobian(airframe_, gains_, ref, y, uy);
  jac = fy + fu * uy;  // chain rule: d f(y, u(y))/dy
}

namespace {
// Sparsity at a generic state: evaluate the analytic Jacobian at a state with every
// entry non-zero and keep the entries that are not identically zero.
template <class Fn>
Eigen::Matrix<bool, 12, 12> PatternOf(Fn jacobian_at) {
  QuadState y;
  y << 0.3, -0.2, 0.7, 0.11, -0.13, 0.17, 0.05, -0.07, 0.3, 0.19, -0.23, 0.29;
  QuadJacobian j = jacobian_at(y);
  return (j.array() != 0.0).matrix();
}
}  // namespace

Eigen::Matrix<bool, 12, 12> ClosedLoopQuadrotor::JacobianPattern() const {
  return PatternOf([this](const QuadState& y) {
    QuadJacobian j;
    EvaluateJacobian(0.37, y, j);
    return j;
  });
}

std::string ClosedLoopQuadrotor::CheckState(double, const State& y) const {
  // The usual case inline (integrators call this after every step; issue 27): finite and
  // bounded (NaN fails the comparison) with both tilt angles well inside (-pi/2, pi/2),
  // as CheckQuadrotorState's own fast path; anything else goes there for the reason.
  if ((y.array().abs() <= 1e8).all() && std::abs(y[kTheta]) < 1.5 && std::abs(y[kPhi]) < 1.5)
    return {};
  return CheckQuadrotorState(y, /*closed_loop=*/true);
}

void OpenLoopQuadrotor::Evaluate(double, const State& y, const ComponentSet& which_set,
                                 State& dydt) const {
  const ComponentMask which = which_set.low();  // a fixed-size model: one word
  QuadrotorDynamics(airframe_, y, AttitudeTrig(y), input_, which, dydt);
}

void OpenLoopQuadrotor::EvaluateJacobian(double, const State& y, Jacobian& jac) const {
  QuadInputJacobian fu;
  QuadrotorDynamicsJacobians(airframe_, y, input_, jac, fu);
}

Eigen::Matrix<bool, 12, 12> OpenLoopQuadrotor::JacobianPattern() const {
  return PatternOf([this](const QuadState& y) {
    QuadJacobian j;
    QuadInputJacobian fu;
    QuadrotorDynamicsJacobians(airframe_, y, QuadInput(4.0, 0.01, -0.02, 0.03), j, fu);
    return j;
  });
}

std::string OpenLoopQuadrotor::CheckState(double, const State& y) const {
  return CheckQuadrotorState(y, /*closed_loop=*/false);
}

}  // namespace quadmr
