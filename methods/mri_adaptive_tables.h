#pragma once
// The coefficient tables of `mri-adaptive` (methods/mri_adaptive.h): the explicit
// MRI-GARK, MERK and MRI-SR couplings with their embeddings, and the inner Runge-Kutta
// tables.
// Plain data, checked by tests/mri_adaptive_test.cc against SUNDIALS 6.4.1 (the method
// rows of ERK33a and ERK45a; ERK22b's rows against MRIStepCoupling_MIStoMRI of the
// Heun-Euler table; the inner tables against ARKodeButcherTable_LoadERK and
// ARKodeButcherTable_LoadDIRK; ralston21 and ss43, SUNDIALS 7.x's default order-2 and
// order-4 ERK tables, are not in 6.4.1: their order conditions are checked instead).
// The MERK and MRI-SR couplings (SUNDIALS 7.2, not in 6.4.1) are checked by
// tests/mri_merk_sr_test.cc: MERK's weights against SUNDIALS' closed forms, and every
// coupling with fF = 0 against the Butcher order conditions of its orders.

#include <array>
#include <string>
#include <vector>

namespace quadmr {

// An explicit MRI-GARK coupling (Sandu, "A class of multirate infinitesimal GARK
// methods", SIAM J. Numer. Anal. 57 (2019) 2300-2327), in SUNDIALS' layout: s stages
// with abscissae 0 = c_0 <= c_1 <= ... <= c_{s-1} = 1, and nmat coupling matrices W^k
// of s + 1 rows: rows 1 .. s-1 give the method's stages, row s the embedding
// (SUNDIALS 7.2's convention: the embedding is the coupling's last row).  Stage i
// (1 <= i <= s-1) solves the fast ODE on [t_n + c_{i-1} H, t_n + c_i H]
//   v' = fF(t, v) + (1 / dc_i) sum_{j < i} gamma_ij(theta) fS(t_n + c_j H, z_j),
//   gamma_ij(theta) = sum_k W^k_ij theta^k,  theta = (t - t_n - c_{i-1} H) / (dc_i H),
// dc_i = c_i - c_{i-1}, from v = z_{i-1}; z_i is its end value.  A stage with dc_i = 0
// is an explicit slow update z_i = z_{i-1} + H sum_j (sum_k W^k_ij / (k + 1)) fS_j.
// y_{n+1} = z_{s-1}.  The embedding is row s taken like a stage from z_{s-2} over
// [c_{s-2}, 1] (SUNDIALS 7.2, mriStepCoupling_GetStageType: its dc is c_{s-1} -
// c_{s-2}).  Coefficients as published with SUNDIALS 7.2 (src/arkode/
// arkode_mri_tables.def); ERK45a's embedding as corrected in Sandu, arXiv:1808.02759.
// The stage algorithm a coupling's rows are read with (methods/mri_adaptive.h).
enum class MriCouplingFamily {
  kGark,          // MRI-GARK: stage i solves over [c_{i-1}, c_i] from z_{i-1} (above)
  kMerk,          // multirate exponential RK: stage groups, each from y_n (below)
  kStageRestart,  // MRI-SR: every stage from y_n over [0, c_i] (below)
};

// MERK (multirate exponential Runge-Kutta: Luan, Chinomona & Reynolds, SIAM J. Sci.
// Comput. 42 (2020) A1245-A1268; tables and embeddings as SUNDIALS 7.2's
// arkode_mri_tables.def has them, which cites Fish, Reynolds & Roberts, J. Comput. Appl.
// Math. 438 (2024) 115534, the embeddings unpublished): stage i solves from y_n at t_n
//   v' = fF(t, v) + r_i(theta),  theta = (t - t_n) / H,  r_i = sum_k theta^k sum_j W^k_ij F_j,
// over [t_n, t_n + c_i H], z_i = v(t_n + c_i H).  r_i is F_0 plus the polynomial in
// theta that vanishes at 0 and takes F_j - F_0 at theta = c_j for the row's nodes j:
// W^0_i0 = 1; for k >= 1, W^k_ij (j > 0) is the theta^k coefficient of node j's basis
// polynomial theta / c_j prod_{l != j} (theta - c_l) / (c_j - c_l), W^k_i0 = -sum_j W^k_ij.
// Rows with the same forcing form a group: one fast solve from y_n through the group's
// abscissae in increasing order gives all its stages.  Row s (abscissa 1) is the
// embedding: the last stage of the next-to-last group; the last group ends in the
// solution (stage s-1, c = 1).
// MRI-SR (Fish, Reynolds & Roberts, "Implicit-explicit multirate infinitesimal
// stage-restart methods", J. Comput. Appl. Math. 438 (2024) 115534; SR43: arXiv:
// 2301.00865; SUNDIALS 7.2's IMEX-MRI-SR tables): stage i (1 <= i <= s, row s the
// embedding with abscissa 1) solves from y_n over [t_n, t_n + c_i H]
//   v' = fF(t, v) + (1 / c_i) sum_k theta^k sum_{j<i} W^k_ij F_j,  theta = (t - t_n) / (c_i H),
// z_i = its end value (c_i may exceed 1); y_{n+1} = z_{s-1}, y^_{n+1} = z_s.  The
// published methods add an implicit slow correction (fS = fSE + fSI; F_j = fS_j in the
// forcing, Fsi_j = fSI(t_n + c_j H, z_j)):
//   z_i = v_i + H sum_{j<i} G_ij Fsi_j + H G_ii fSI(t_n + c_i H, z_i),
// v_i the stage's fast solve end value: an implicit solve where G_ii != 0 (SUNDIALS
// 7.2's mriStep_TakeStepMRISR; the embedding row s has no diagonal).  G is stored
// (`G`, SUNDIALS' G[0]); with slow_implicit = none (the default) fSI = 0 and the
// coupling runs in its explicit form (G unused).
struct MriGarkCoupling {
  static constexpr int kMaxStages = 12;
  static constexpr int kMaxMatrices = 4;
  static constexpr int kMaxGroups = 5;
  std::string name;  // "ERK22b", "ERK33a", "ERK45a", "MERK21" .. "MERK54", "IMEX_MRI_SR21" ..
  int order = 0;            // q, of y_{n+1}
  int embedding_order = 0;  // p, of the embedded solution
  int stages = 0;           // s
  int nmat = 0;
  MriCouplingFamily family = MriCouplingFamily::kGark;
  std::array<double, kMaxStages> c{};
  // W[k][i][j], i = 0 .. s (row s: the embedding), j = 0 .. s-1.
  std::array<std::array<std::array<double, kMaxStages>, kMaxStages + 1>, kMaxMatrices> W{};
  // kStageRestart: the implicit slow coupling G[i][j], i = 0 .. s (row s: the
  // embedding), j <= i (SUNDIALS' G[0]; these methods have one G matrix).
  std::array<std::array<double, kMaxStages>, kMaxStages + 1> G{};
  // kMerk: the stage groups in their order, each its stages in solve order (-1 ends one).
  int ngroup = 0;
  std::array<std::array<int, kMaxStages + 1>, kMaxGroups> group{};
};

// A Runge-Kutta table for the fast ODE, with an embedding where it has one: explicit
// (A strictly lower triangular) or diagonally implicit (`implicit`: A lower triangular,
// a stage with A_ii != 0 is solved by Newton; methods/mri_adaptive.h, inner = dirk).
struct InnerRkTable {
  static constexpr int kMaxStages = 7;
  std::string name;  // "rk3", "rk4", "ralston21", "bs32", "ss43", "dp54"; implicit: "esdirk32", "esdirk43"
  int order = 0;             // of b
  int embedding_order = 0;   // of bhat; 0: no embedding (fixed step only)
  int stages = 0;
  bool fsal = false;  // last stage at c = 1 with A's last row = b: reused as the next first
  bool implicit = false;  // a DIRK table (A_ii read); else explicit
  std::array<double, kMaxStages> c{}, b{}, bhat{};
  std::array<std::array<double, kMaxStages>, kMaxStages> A{};
};

// The couplings and inner tables by name, in a fixed order: the MRI-GARK family
// (ERK22b, ERK33a, ERK45a), then the MERK and MRI-SR families.
const std::vector<MriGarkCoupling>& MriGarkCouplings();
const std::vector<MriGarkCoupling>& MerkAndStageRestartCouplings();
const std::vector<InnerRkTable>& InnerRkTables();
// Looks a coupling (of any family) up by its name, with or without SUNDIALS' prefixes
// (ARKODE_, MRI_GARK_); nullptr when unknown.
const MriGarkCoupling* FindMriGarkCoupling(const std::string& name);
const InnerRkTable* FindInnerRkTable(const std::string& name);

}  // namespace quadmr
