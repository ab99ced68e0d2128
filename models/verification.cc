#include "models/verification.h"

#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>

namespace quadmr {

namespace {
struct KprForcing {
  double r, rdot, s, sdot, v_true;
};
KprForcing Forcing(const KprParams& p, double t) {
  const double s = std::cos(p.omega * t);
  return {0.5 * std::cos(t), -0.5 * std::sin(t), s, -p.omega * std::sin(p.omega * t),
          std::sqrt(2.0 + s)};
}
}  // namespace

void KprSystem::Evaluate(double t, const State& y, const ComponentSet& which_set,
                         State& dydt) const {
  const ComponentMask which = which_set.low();  // a fixed-size model: one word
  const KprForcing f = Forcing(p_, t);
  const double u = y[0], v = y[1];
  const double a = (-1.0 + u * u - f.r) / (2.0 * u);
  const double b = (-2.0 + v * v - f.s) / (2.0 * v);
  if (which & Bit(0)) dydt[0] = p_.G * a + p_.e * b + f.rdot / (2.0 * u);
  if (which & Bit(1)) dydt[1] = p_.e * a - b + f.sdot / (2.0 * f.v_true);
}

void KprSystem::EvaluateJacobian(double t, const State& y, Jacobian& jac) const {
  // da/du = (1 + (1 + r)/u^2)/2, db/dv = (1 + (2 + s)/v^2)/2, as ark_kpr_mri.c's Jn.
  const KprForcing f = Forcing(p_, t);
  const double u = y[0], v = y[1];
  const double da = 0.5 + (1.0 + f.r) / (2.0 * u * u);
  const double db = 0.5 + (2.0 + f.s) / (2.0 * v * v);
  jac(0, 0) = p_.G * da - f.rdot / (2.0 * u * u);
  jac(0, 1) = p_.e * db;
  jac(1, 0) = p_.e * da;
  jac(1, 1) = -db;
}

void KprExplicitPart::Evaluate(double t, const Vector<2>& y, Vector<2>& g) const {
  g[0] = -0.5 * std::sin(t) / (2.0 * y[0]);
  g[1] = 0.0;
}

void KprExplicitPart::Jacobian(double t, const Vector<2>& y, Matrix<2>& jac) const {
  jac.setZero();
  jac(0, 0) = 0.5 * std::sin(t) / (2.0 * y[0] * y[0]);
}

KprSystem::State KprSystem::Exact(double t) const {
  const KprForcing f = Forcing(p_, t);
  return State(std::sqrt(1.0 + f.r), f.v_true);
}

namespace {
struct KprChirpForcing {
  double r, rdot, s, sdot;
};
KprChirpForcing ChirpForcing(const KprChirpParams& p, double t) {
  const double d = t - 2.0, E = std::exp(-d * d);
  const double phase = p.omega * t * (1.0 + E);
  return {std::cos(t), -std::sin(t), std::cos(phase),
          -std::sin(phase) * p.omega * (1.0 + E * (1.0 - 2.0 * t * d))};
}
}  // namespace

void KprChirpSystem::Evaluate(double t, const State& y, const ComponentSet& which_set,
                              State& dydt) const {
  const ComponentMask which = which_set.low();  // a fixed-size model: one word
  const KprChirpForcing f = ChirpForcing(p_, t);
  const double u = y[0], v = y[1];
  const double a = (-2.0 + u * u - f.r) / (2.0 * u);
  const double b = (-2.0 + v * v - f.s) / (2.0 * v);
  if (which & Bit(0)) dydt[0] = p_.G * a + p_.e * b + f.rdot / (2.0 * u);
  if (which & Bit(1)) dydt[1] = p_.e * a - b + f.sdot / (2.0 * v);
}

void KprChirpSystem::EvaluateJacobian(double t, const State& y, Jacobian& jac) const {
  // da/du = 1 - (u^2 - r - 2)/(2u^2), db/dv = 1 - (v^2 - s - 2)/(2v^2), as the example's Jn.
  const KprChirpForcing f = ChirpForcing(p_, t);
  const double u = y[0], v = y[1];
  const double da = 1.0 - (u * u - f.r - 2.0) / (2.0 * u * u);
  const double db = 1.0 - (v * v - f.s - 2.0) / (2.0 * v * v);
  jac(0, 0) = p_.G * da - f.rdot / (2.0 * u * u);
  jac(0, 1) = p_.e * db;
  jac(1, 0) = p_.e * da;
  jac(1, 1) = -db - f.sdot / (2.0 * v * v);
}

void KprChirpExplicitPart::Evaluate(double t, const Vector<2>& y, Vector<2>& g) const {
  g[0] = -std::sin(t) / (2.0 * y[0]);
  g[1] = 0.0;
}

void KprChirpExplicitPart::Jacobian(double t, const Vector<2>& y, Matrix<2>& jac) const {
  jac.setZero();
  jac(0, 0) = std::sin(t) / (2.0 * y[0] * y[0]);
}

KprChirpSystem::State KprChirpSystem::Exact(double t) const {
  const KprChirpForcing f = ChirpForcing(p_, t);
  return State(std::sqrt(2.0 + f.r), std::sqrt(2.0 + f.s));
}

void Linear2System::Evaluate(double, const State& y, const ComponentSet& which_set,
                             State& dydt) const {
  const ComponentMask which = which_set.low();  // a fixed-size model: one word
  if (which & Bit(0)) dydt[0] = p_.a * y[0] + p_.b * y[1];
  if (which & Bit(1)) dydt[1] = p_.c * y[0] + p_.d * y[1];
}

Matrix<2> Linear2System::A() const {
  Matrix<2> a;
  a << p_.a, p_.b, p_.c, p_.d;
  return a;
}

void Linear2System::EvaluateJacobian(double, const State&, Jacobian& jac) const { jac = A(); }

Linear2System::State Linear2System::Exact(double t, double t0, const State& y0) const {
  const Matrix<2> e = (A() * (t - t0)).exp();
  return e * y0;
}

// --- brusselator ----------------------------------------------------------------------

BrusselatorSystem::BrusselatorSystem(const BrusselatorParams& p)
    : p_(p),
      example_(
          "example", "ark_brusselator_mri.c's: fF = (b - w)/eps in w' alone, fS the rest",
          // fs of the example
          [a = p.a](double, const Vector<3>& y, Vector<3>& fs) {
            const double u = y[0], v = y[1], w = y[2];
            fs[0] = a - (w + 1.0) * u + v * u * u;
            fs[1] = w * u - v * u * u;
            fs[2] = -w * u;
          },
          // ff of the example
          [b = p.b, eps = p.eps](double, const Vector<3>& y, Vector<3>& ff) {
            ff[0] = 0.0;
            ff[1] = 0.0;
            ff[2] = (b - y[2]) / eps;
          },
          [eps = p.eps](double, const Vector<3>&, Matrix<3>& jac) {
            jac.setZero();
            jac(2, 2) = -1.0 / eps;
          }) {}

void BrusselatorSystem::Evaluate(double, const State& y, const ComponentSet& which_set,
                                 State& dydt) const {
  const ComponentMask which = which_set.low();
  const double u = y[0], v = y[1], w = y[2];
  // Each term as the example's fs and ff compute it, w' as fS + fF in that order, so
  // that f is bitwise fS + fF.
  if (which & Bit(0)) dydt[0] = p_.a - (w + 1.0) * u + v * u * u;
  if (which & Bit(1)) dydt[1] = w * u - v * u * u;
  if (which & Bit(2)) dydt[2] = -w * u + (p_.b - w) / p_.eps;
}

void BrusselatorSystem::EvaluateJacobian(double, const State& y, Jacobian& jac) const {
  const double u = y[0], v = y[1], w = y[2];
  jac << -(w + 1.0) + 2.0 * u * v, u * u, -u,  //
      w - 2.0 * u * v, -u * u, u,              //
      -w, 0.0, -1.0 / p_.eps - u;
}

// --- two-way coupling -------------------------------------------------------------------

TwoWayCoupleSystem::TwoWayCoupleSystem(const TwoWayCoupleParams& p)
    : p_(p),
      example_(
          "example", "ark_twowaycouple_mri.c's: fF = (c v, -c u, u), fS = (w, 0, -w)",
          [](double, const Vector<3>& y, Vector<3>& fs) {
            fs[0] = y[2];
            fs[1] = 0.0;
            fs[2] = -y[2];
          },
          [c = p.c](double, const Vector<3>& y, Vector<3>& ff) {
            ff[0] = c * y[1];
            ff[1] = -c * y[0];
            ff[2] = y[0];
          },
          [c = p.c](double, const Vector<3>&, Matrix<3>& jac) {
            jac << 0.0, c, 0.0, -c, 0.0, 0.0, 1.0, 0.0, 0.0;
          }) {}

void TwoWayCoupleSystem::Evaluate(double, const State& y, const ComponentSet& which_set,
                                  State& dydt) const {
  const ComponentMask which = which_set.low();
  if (which & Bit(0)) dydt[0] = p_.c * y[1] + y[2];
  if (which & Bit(1)) dydt[1] = -p_.c * y[0];
  if (which & Bit(2)) dydt[2] = -y[2] + y[0];
}

Matrix<3> TwoWayCoupleSystem::A() const {
  Matrix<3> a;
  a << 0.0, p_.c, 1.0, -p_.c, 0.0, 0.0, 1.0, 0.0, -1.0;
  return a;
}

void TwoWayCoupleSystem::EvaluateJacobian(double, const State&, Jacobian& jac) const { jac = A(); }

TwoWayCoupleSystem::State TwoWayCoupleSystem::Exact(double t, double t0, const State& y0) const {
  const Matrix<3> e = (A() * (t - t0)).exp();
  return e * y0;
}

}  // namespace quadmr
