// The vehicle of the control application (onboard loops of SPEC 5) and the outer loop's
// eq. (2)-(3): Jacobian against finite differences, hover equilibrium, and the signs
// (a reference ahead, to the side, above or at a yaw is approached).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "methods/rk4.h"
#include "control/outer_loop.h"
#include "control/vehicle.h"

namespace quadmr::control {
namespace {

QuadState Hover() {
  QuadState y = QuadState::Zero();
  y[kZ] = 1.0;
  return y;
}

QuadState Generic() {
  QuadState y;
  y << 0.3, -0.2, 1.1, 0.11, -0.13, 0.07, 0.05, -0.04, 0.3, 0.19, -0.23, 0.29;
  return y;
}

void ExpectJacobianMatchesFiniteDifferences(const OnboardVehicle& v, const QuadState& y) {
  QuadJacobian jac;
  v.EvaluateJacobian(0.0, y, jac);
  const double eps = 1e-6;
  for (int j = 0; j < 12; ++j) {
    QuadState yp = y, ym = y, fp, fm;
    yp[j] += eps;
    ym[j] -= eps;
    v.Evaluate(0.0, yp, AllComponents(12), fp);
    v.Evaluate(0.0, ym, AllComponents(12), fm);
    const QuadState fd = (fp - fm) / (2 * eps);
    for (int i = 0; i < 12; ++i)
      EXPECT_NEAR(jac(i, j), fd[i], 1e-6 * (1 + std::abs(fd[i]))) << "d f_" << i << " / d y_" << j;
  }
}

TEST(OnboardVehicle, JacobianMatchesFiniteDifferencesOnBothInterfaces) {
  for (VehicleInterface interface : {VehicleInterface::kTum, VehicleInterface::kTilt}) {
    OnboardVehicle v(Airframe{}, OnboardGains{}, interface);
    v.SetCommand({0.3, -0.2, 0.4, 0.1});  // tilt set-points inside the clip
    ExpectJacobianMatchesFiniteDifferences(v, Generic());
  }
}

TEST(OnboardVehicle, HoversInPlaceUnderTheZeroCommand) {
  for (VehicleInterface interface : {VehicleInterface::kTum, VehicleInterface::kTilt}) {
    OnboardVehicle v(Airframe{}, OnboardGains{}, interface);
    QuadState f;
    v.Evaluate(0.0, Hover(), AllComponents(12), f);
    EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-15);
  }
}

// The tum interface is a heading-frame velocity set-point: after a few seconds the
// vehicle flies at cmd * v_max in the heading frame, whatever its yaw.
TEST(OnboardVehicle, TumCommandsAreHeadingFrameVelocities) {
  for (double psi : {0.0, std::numbers::pi / 2}) {
    OnboardVehicle v(Airframe{}, OnboardGains{}, VehicleInterface::kTum);
    v.SetCommand({0.5, 0.25, 0.2, 0.0});
    Rk4<12> rk4(v, Partition{"none", 12, 0}, 0.001);
    QuadState y0 = Hover();
    y0[kPsi] = psi;
    rk4.Reset(0.0, y0);
    ASSERT_TRUE(rk4.AdvanceTo(6.0));
    const QuadState& y = rk4.y();
    const double vxb = std::cos(psi) * y[kVx] + std::sin(psi) * y[kVy];
    const double vyb = -std::sin(psi) * y[kVx] + std::cos(psi) * y[kVy];
    // The P velocity loops settle where they balance the drag c_d v: at equilibrium
    // theta = theta_d and g theta = c_d v give v = k_v v_ref / (k_v + c_d), and
    // vz = k_vz v_z,ref / (k_vz + c_d).
    const double kv = 2.0, kvz = 3.0, cd = 0.1;
    EXPECT_NEAR(vxb, kv * 0.5 / (kv + cd), 1e-3) << "psi = " << psi;
    EXPECT_NEAR(vyb, kv * 0.25 / (kv + cd), 1e-3) << "psi = " << psi;
    EXPECT_NEAR(y[kVz], kvz * 0.2 / (kvz + cd), 1e-3);
    EXPECT_LT(y[kPhi], 0.0) << "moving toward +y_b takes a negative roll in eq. (1)'s axes";
  }
}

// Eq. (2)-(3) with the true state fed back at 40 Hz (commands held in between): each
// reference is approached, also when the vehicle faces +y (eq. (2)'s rotation).
TEST(OuterLoop, ReferencesAheadBesideAboveAndAtAYawAreApproached) {
  struct Case {
    const char* what;
    ReferencePose ref;
    int state;
    double psi0;
  };
  const Case cases[] = {
      {"ahead in x", {1, 0, 1, 0}, kX, 0.0},
      {"in y", {0, 1, 1, 0}, kY, 0.0},
      {"above", {0, 0, 2, 0}, kZ, 0.0},
      {"at a yaw", {0, 0, 1, 0.5}, kPsi, 0.0},
      {"ahead in x, facing +y", {1, 0, 1, std::numbers::pi / 2}, kX, std::numbers::pi / 2},
      {"in y, facing +y", {0, 1, 1, std::numbers::pi / 2}, kY, std::numbers::pi / 2},
  };
  for (const Case& c : cases) {
    OnboardVehicle v(Airframe{}, OnboardGains{}, VehicleInterface::kTum);
    Rk4<12> rk4(v, Partition{"none", 12, 0}, 0.001);
    QuadState y0 = Hover();
    y0[kPsi] = c.psi0;
    rk4.Reset(0.0, y0);
    const double start_error = std::abs((c.state == kX   ? c.ref.x
                                         : c.state == kY ? c.ref.y
                                         : c.state == kZ ? c.ref.z
                                                         : c.ref.psi) -
                                        y0[c.state]);
    double moved = 0.0;
    for (int k = 1; k <= 120; ++k) {  // 3 s
      v.SetCommand(OuterLoop(OuterLoopGains{}, OnboardGains{}, c.ref, rk4.y()));
      ASSERT_TRUE(rk4.AdvanceTo(0.025 * k));
      if (k == 8) moved = rk4.y()[c.state] - y0[c.state];  // 0.2 s: the direction
    }
    const double target = c.state == kX   ? c.ref.x
                          : c.state == kY ? c.ref.y
                          : c.state == kZ ? c.ref.z
                                          : c.ref.psi;
    EXPECT_GT(moved * (target - y0[c.state]), 0.0) << c.what << ": first motion away from it";
    // k_y = k_z = k_psi = 0.1 make those loops slow (time constants near 3.5 s for y,
    // 10 s for z and psi), so 3 s only shrink the error, not remove it.
    EXPECT_LT(std::abs(target - rk4.y()[c.state]), 0.95 * start_error) << c.what;
  }
}

TEST(OuterLoop, ClipsEveryCommandToTheUnitInterval) {
  const ReferencePose far{100, -100, 50, 3.0};
  const Command c = OuterLoop(OuterLoopGains{}, OnboardGains{}, far, Hover());
  EXPECT_EQ(c.pitch, 1.0);
  EXPECT_EQ(c.roll, -1.0);
  EXPECT_EQ(c.vz, 1.0);
  EXPECT_GT(c.yaw, 0.0);
  EXPECT_LE(c.yaw, 1.0);
}

}  // namespace
}  // namespace quadmr::control
