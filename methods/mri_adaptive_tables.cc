#include "methods/mri_adaptive_tables.h"

#include <algorithm>

namespace quadmr {

namespace {

// ERK22b: the MIS coupling of the Heun-Euler pair (c = 0, 1; a21 = 1; b = 1/2, 1/2;
// embedding d = 1, 0), as SUNDIALS 7.2 builds it (MRIStepCoupling_MIStoMRI): padded with
// a stage at c = 1 since A's last row is not b, rows A_i - A_{i-1}, the padded row
// b - A_last, the embedding row d - A_last = 0.  So z_1 is the fast solution forced by
// fS(y_n) (multirate Euler, order 1, the embedding), and y_{n+1} = z_1 + H/2 (fS_1 - fS_0).
MriGarkCoupling Erk22b() {
  MriGarkCoupling m;
  m.name = "ERK22b";
  m.order = 2;
  m.embedding_order = 1;
  m.stages = 3;
  m.nmat = 1;
  m.c = {0.0, 1.0, 1.0};
  m.W[0][1][0] = 1.0;
  m.W[0][2][0] = -0.5;
  m.W[0][2][1] = 0.5;
  // m.W[0][3][*] = 0: the embedding is z_1.
  return m;
}

MriGarkCoupling Erk33a() {
  MriGarkCoupling m;
  m.name = "ERK33a";
  m.order = 3;
  m.embedding_order = 2;
  m.stages = 4;
  m.nmat = 2;
  m.c = {0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0};
  auto& W0 = m.W[0];
  auto& W1 = m.W[1];
  W0[1][0] = 1.0 / 3.0;
  W0[2][0] = -1.0 / 3.0;
  W0[2][1] = 2.0 / 3.0;
  W0[3][1] = -2.0 / 3.0;
  W0[3][2] = 1.0;
  W0[4][0] = 1.0 / 12.0;
  W0[4][1] = -1.0 / 3.0;
  W0[4][2] = 7.0 / 12.0;
  W1[3][0] = 0.5;
  W1[3][2] = -0.5;
  return m;
}

MriGarkCoupling Erk45a() {
  MriGarkCoupling m;
  m.name = "ERK45a";
  m.order = 4;
  m.embedding_order = 3;
  m.stages = 6;
  m.nmat = 2;
  m.c = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};
  auto& W0 = m.W[0];
  auto& W1 = m.W[1];
  W0[1][0] = 0.2;
  W0[2][0] = -53.0 / 16.0;
  W0[2][1] = 281.0 / 80.0;
  W0[3][0] = -36562993.0 / 71394880.0;
  W0[3][1] = 34903117.0 / 17848720.0;
  W0[3][2] = -88770499.0 / 71394880.0;
  W0[4][0] = -7631593.0 / 71394880.0;
  W0[4][1] = -166232021.0 / 35697440.0;
  W0[4][2] = 6068517.0 / 1519040.0;
  W0[4][3] = 8644289.0 / 8924360.0;
  W0[5][0] = 277061.0 / 303808.0;
  W0[5][1] = -209323.0 / 1139280.0;
  W0[5][2] = -1360217.0 / 1139280.0;
  W0[5][3] = -148789.0 / 56964.0;
  W0[5][4] = 147889.0 / 45120.0;
  W0[6][0] = -88227.0 / 47470.0;
  W0[6][1] = 756870829.0 / 340217490.0;
  W0[6][2] = -713704111.0 / 1360869960.0;
  W0[6][3] = -31967827.0 / 340217490.0;
  W0[6][4] = 129673.0 / 286680.0;
  W1[2][0] = 503.0 / 80.0;
  W1[2][1] = -503.0 / 80.0;
  W1[3][0] = -1365537.0 / 35697440.0;
  W1[3][1] = 4963773.0 / 7139488.0;
  W1[3][2] = -1465833.0 / 2231090.0;
  W1[4][0] = 66974357.0 / 35697440.0;
  W1[4][1] = 21445367.0 / 7139488.0;
  W1[4][2] = -3.0;
  W1[4][3] = -8388609.0 / 4462180.0;
  W1[5][0] = -18227.0 / 7520.0;
  W1[5][1] = 2.0;
  W1[5][2] = 1.0;
  W1[5][3] = 5.0;
  W1[5][4] = -41933.0 / 7520.0;
  W1[6][0] = 6213.0 / 1880.0;
  W1[6][1] = -6213.0 / 1880.0;
  return m;
}

// A MERK coupling from its abscissae c_1 .. c_{s-1} (c_0 = 0, c_{s-1} = 1), the nodes
// of each row's forcing (stages whose F_j - F_0 the row's polynomial interpolates; row
// s, the embedding, at abscissa 1) and the stage groups.  W follows from the nodes
// (mri_adaptive_tables.h): W^0_i0 = 1, and with the nodes x_j = c_j of row i the basis
// polynomial of node j, theta / x_j prod_{l != j} (theta - x_l) / (x_j - x_l), expanded
// in powers of theta gives W^k_ij; W^k_i0 = -sum_j W^k_ij for k >= 1.
MriGarkCoupling Merk(const char* name, int order, const std::vector<double>& c,
                     const std::vector<std::vector<int>>& nodes,
                     const std::vector<std::vector<int>>& groups) {
  MriGarkCoupling m;
  m.name = name;
  m.order = order;
  m.embedding_order = order - 1;
  m.family = MriCouplingFamily::kMerk;
  m.stages = static_cast<int>(c.size());
  m.nmat = 1;
  for (size_t i = 0; i < c.size(); ++i) m.c[i] = c[i];
  for (int i = 1; i <= m.stages; ++i) {
    m.W[0][static_cast<size_t>(i)][0] = 1.0;
    const auto& row = nodes[static_cast<size_t>(i - 1)];
    m.nmat = std::max(m.nmat, static_cast<int>(row.size()) + 1);
    for (int j : row) {
      // poly[k] = coefficient of theta^k of node j's basis polynomial.
      std::array<double, MriGarkCoupling::kMaxMatrices> poly{};
      poly[1] = 1.0 / m.c[static_cast<size_t>(j)];
      int degree = 1;
      for (int l : row) {
        if (l == j) continue;
        const double xl = m.c[static_cast<size_t>(l)];
        const double scale = 1.0 / (m.c[static_cast<size_t>(j)] - xl);
        // poly *= (theta - xl) * scale
        for (int k = degree + 1; k >= 1; --k)
          poly[static_cast<size_t>(k)] = (poly[static_cast<size_t>(k - 1)] -
                                          xl * poly[static_cast<size_t>(k)]) * scale;
        poly[0] = -xl * poly[0] * scale;
        ++degree;
      }
      for (int k = 1; k <= degree; ++k) {
        m.W[static_cast<size_t>(k)][static_cast<size_t>(i)][static_cast<size_t>(j)] += poly[static_cast<size_t>(k)];
        m.W[static_cast<size_t>(k)][static_cast<size_t>(i)][0] -= poly[static_cast<size_t>(k)];
      }
    }
  }
  m.ngroup = static_cast<int>(groups.size());
  for (auto& g : m.group) g.fill(-1);
  for (size_t g = 0; g < groups.size(); ++g)
    for (size_t k = 0; k < groups[g].size(); ++k) m.group[g][k] = groups[g][k];
  return m;
}

// MERK21: c = (0, 1/2, 1).  Stage 1 and the embedding (row 3, order 1: multirate Euler
// forced by F_0) in one group; the solution interpolates F_1 linearly.
MriGarkCoupling Merk21() {
  return Merk("MERK21", 2, {0.0, 0.5, 1.0}, {{}, {1}, {}}, {{1, 3}, {2}});
}

// MERK32: c = (0, 1/2, 2/3, 1); the embedding (row 4) is stage 2's polynomial to 1.
MriGarkCoupling Merk32() {
  return Merk("MERK32", 3, {0.0, 0.5, 2.0 / 3.0, 1.0}, {{}, {1}, {2}, {1}},
              {{1}, {2, 4}, {3}});
}

// MERK43: c = (0, 1/2, 1/2, 1/3, 5/6, 1/3, 1).
MriGarkCoupling Merk43() {
  return Merk("MERK43", 4, {0.0, 0.5, 0.5, 1.0 / 3.0, 5.0 / 6.0, 1.0 / 3.0, 1.0},
              {{}, {1}, {1}, {2, 3}, {2, 3}, {4, 5}, {2, 3}},
              {{1}, {3, 2}, {5, 4, 7}, {6}});
}

// MERK54: c = (0, 1/2, 1/2, 1/3, 1/2, 1/3, 1/4, 7/10, 1/2, 2/3, 1).
MriGarkCoupling Merk54() {
  return Merk("MERK54", 5,
              {0.0, 0.5, 0.5, 1.0 / 3.0, 0.5, 1.0 / 3.0, 0.25, 0.7, 0.5, 2.0 / 3.0, 1.0},
              {{}, {1}, {1}, {2, 3}, {2, 3}, {2, 3}, {4, 5, 6}, {4, 5, 6}, {4, 5, 6},
               {7, 8, 9}, {4, 5, 6}},
              {{1}, {3, 2}, {6, 5, 4}, {8, 9, 7, 11}, {10}});
}

// IMEX-MRI-SR21 (Fish, Reynolds & Roberts 2024): W and the implicit coupling G.
MriGarkCoupling Sr21() {
  MriGarkCoupling m;
  m.name = "IMEX_MRI_SR21";
  m.order = 2;
  m.embedding_order = 1;
  m.family = MriCouplingFamily::kStageRestart;
  m.stages = 4;
  m.nmat = 1;
  m.c = {0.0, 3.0 / 5.0, 4.0 / 15.0, 1.0};
  auto& W0 = m.W[0];
  W0[1][0] = 3.0 / 5.0;
  W0[2][0] = 14.0 / 165.0;
  W0[2][1] = 2.0 / 11.0;
  W0[3][0] = -13.0 / 54.0;
  W0[3][1] = 137.0 / 270.0;
  W0[3][2] = 11.0 / 15.0;
  W0[4][0] = -0.25;
  W0[4][1] = 0.5;
  W0[4][2] = 0.75;
  auto& G = m.G;
  G[1][0] = -11.0 / 23.0;
  G[1][1] = 11.0 / 23.0;
  G[2][0] = -6692.0 / 52371.0;
  G[2][1] = -18355.0 / 52371.0;
  G[2][2] = 11.0 / 23.0;
  G[3][0] = 11621.0 / 90666.0;
  G[3][1] = -215249.0 / 226665.0;
  G[3][2] = 17287.0 / 50370.0;
  G[3][3] = 11.0 / 23.0;
  G[4][0] = -31.0 / 12.0;
  G[4][1] = -1.0 / 6.0;
  G[4][2] = 11.0 / 4.0;
  return m;
}

// IMEX-MRI-SR32 (same paper); c_3 = 17/15 > 1.
MriGarkCoupling Sr32() {
  MriGarkCoupling m;
  m.name = "IMEX_MRI_SR32";
  m.order = 3;
  m.embedding_order = 2;
  m.family = MriCouplingFamily::kStageRestart;
  m.stages = 5;
  m.nmat = 2;
  m.c = {0.0, 23.0 / 34.0, 4.0 / 5.0, 17.0 / 15.0, 1.0};
  auto& W0 = m.W[0];
  auto& W1 = m.W[1];
  W0[1][0] = 23.0 / 34.0;
  W0[2][0] = 71.0 / 70.0;
  W0[2][1] = -3.0 / 14.0;
  W0[3][0] = 124.0 / 1155.0;
  W0[3][1] = 4.0 / 7.0;
  W0[3][2] = 5.0 / 11.0;
  W0[4][0] = 162181.0 / 187680.0;
  W0[4][1] = 119.0 / 1380.0;
  W0[4][2] = 11.0 / 32.0;
  W0[4][3] = -5.0 / 17.0;
  W0[5][0] = 76355.0 / 74834.0;
  W0[5][1] = -46.0 / 31.0;
  W0[5][2] = 67.0 / 34.0;
  W0[5][3] = -36.0 / 71.0;
  W1[2][0] = -14453.0 / 63825.0;
  W1[2][1] = 14453.0 / 63825.0;
  W1[3][0] = -2101267877.0 / 1206582300.0;
  W1[3][1] = 2476735438.0 / 301645575.0;
  W1[3][2] = -13575085.0 / 2098404.0;
  W1[4][0] = -762580446799.0 / 588660102960.0;
  W1[4][1] = 11083240219.0 / 4328383110.0;
  W1[4][2] = -211274129.0 / 100368304.0;
  W1[4][3] = 89562055.0 / 106641323.0;
  W1[5][0] = -3732974.0 / 2278035.0;
  W1[5][1] = 13857574.0 / 2278035.0;
  W1[5][2] = -52.0 / 9.0;
  W1[5][3] = 4.0 / 3.0;
  auto& G = m.G;
  G[1][0] = -4.0 / 7.0;
  G[1][1] = 4.0 / 7.0;
  G[2][0] = -2707004.0 / 3127425.0;
  G[2][1] = 919904.0 / 3127425.0;
  G[2][2] = 4.0 / 7.0;
  G[3][0] = 852879271.0 / 703839675.0;
  G[3][1] = -1575000496.0 / 703839675.0;
  G[3][2] = 5.0 / 11.0;
  G[3][3] = 4.0 / 7.0;
  G[4][0] = 43136869.0 / 2019912118.0;
  G[4][1] = -73810600.0 / 1009956059.0;
  G[4][2] = -17653551.0 / 87822266.0;
  G[4][3] = -13993902.0 / 43911133.0;
  G[4][4] = 4.0 / 7.0;
  G[5][0] = -179.0 / 4140.0;
  G[5][1] = 799.0 / 14490.0;
  G[5][2] = 1.0 / 14.0;
  G[5][3] = -1.0 / 12.0;
  return m;
}

// IMEX-MRI-SR43 (Fish, Reynolds & Roberts, arXiv:2301.00865).
MriGarkCoupling Sr43() {
  MriGarkCoupling m;
  m.name = "IMEX_MRI_SR43";
  m.order = 4;
  m.embedding_order = 3;
  m.family = MriCouplingFamily::kStageRestart;
  m.stages = 7;
  m.nmat = 2;
  m.c = {0.0, 0.25, 0.75, 11.0 / 20.0, 0.5, 1.0, 1.0};
  auto& W0 = m.W[0];
  auto& W1 = m.W[1];
  W0[1][0] = 0.25;
  W0[2][0] = 9.0 / 8.0;
  W0[2][1] = -3.0 / 8.0;
  W0[3][0] = 187.0 / 2340.0;
  W0[3][1] = 7.0 / 9.0;
  W0[3][2] = -4.0 / 13.0;
  W0[4][0] = 64.0 / 165.0;
  W0[4][1] = 1.0 / 6.0;
  W0[4][2] = -3.0 / 5.0;
  W0[4][3] = 6.0 / 11.0;
  W0[5][0] = 1816283.0 / 549120.0;
  W0[5][1] = -2.0 / 9.0;
  W0[5][2] = -4.0 / 11.0;
  W0[5][3] = -1.0 / 6.0;
  W0[5][4] = -2561809.0 / 1647360.0;
  W0[6][1] = 7.0 / 11.0;
  W0[6][2] = -2203.0 / 264.0;
  W0[6][3] = 10825.0 / 792.0;
  W0[6][4] = -85.0 / 12.0;
  W0[6][5] = 841.0 / 396.0;
  W0[7][0] = 1.0 / 400.0;
  W0[7][1] = 49.0 / 12.0;
  W0[7][2] = 43.0 / 6.0;
  W0[7][3] = -7.0 / 10.0;
  W0[7][4] = -85.0 / 12.0;
  W0[7][5] = -2963.0 / 1200.0;
  W1[2][0] = -11.0 / 4.0;
  W1[2][1] = 11.0 / 4.0;
  W1[3][0] = -1228.0 / 2925.0;
  W1[3][1] = -92.0 / 225.0;
  W1[3][2] = 808.0 / 975.0;
  W1[4][0] = -2572.0 / 2805.0;
  W1[4][1] = 167.0 / 255.0;
  W1[4][2] = 199.0 / 136.0;
  W1[4][3] = -1797.0 / 1496.0;
  W1[5][0] = -1816283.0 / 274560.0;
  W1[5][1] = 253.0 / 36.0;
  W1[5][2] = -23.0 / 44.0;
  W1[5][3] = 76.0 / 3.0;
  W1[5][4] = -20775791.0 / 823680.0;
  W1[6][1] = 107.0 / 132.0;
  W1[6][2] = 1289.0 / 88.0;
  W1[6][3] = -9275.0 / 792.0;
  W1[6][5] = -371.0 / 99.0;
  W1[7][0] = -1.0 / 200.0;
  W1[7][1] = -137.0 / 24.0;
  W1[7][2] = -235.0 / 16.0;
  W1[7][3] = 1237.0 / 80.0;
  W1[7][5] = 2963.0 / 600.0;
  auto& G = m.G;
  G[1][0] = -1.0 / 4.0;
  G[1][1] = 1.0 / 4.0;
  G[2][0] = 1.0 / 4.0;
  G[2][1] = -1.0 / 2.0;
  G[2][2] = 1.0 / 4.0;
  G[3][0] = 13.0 / 100.0;
  G[3][1] = -7.0 / 30.0;
  G[3][2] = -11.0 / 75.0;
  G[3][3] = 1.0 / 4.0;
  G[4][0] = 6.0 / 85.0;
  G[4][1] = -301.0 / 1360.0;
  G[4][2] = -99.0 / 544.0;
  G[4][3] = 45.0 / 544.0;
  G[4][4] = 1.0 / 4.0;
  G[5][1] = -9.0 / 4.0;
  G[5][2] = -19.0 / 48.0;
  G[5][3] = -75.0 / 16.0;
  G[5][4] = 85.0 / 12.0;
  G[5][5] = 1.0 / 4.0;
  return m;
}

// Kutta's third-order method (SPEC 1.4's `rk3`, the table ark_kpr_mri.c builds).
InnerRkTable Rk3() {
  InnerRkTable t;
  t.name = "rk3";
  t.order = 3;
  t.stages = 3;
  t.c = {0.0, 0.5, 1.0};
  t.A[1][0] = 0.5;
  t.A[2][0] = -1.0;
  t.A[2][1] = 2.0;
  t.b = {1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0};
  return t;
}

// The classic fourth-order method (`rk4`).
InnerRkTable Rk4() {
  InnerRkTable t;
  t.name = "rk4";
  t.order = 4;
  t.stages = 4;
  t.c = {0.0, 0.5, 0.5, 1.0};
  t.A[1][0] = 0.5;
  t.A[2][1] = 0.5;
  t.A[3][2] = 1.0;
  t.b = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
  return t;
}

// Bogacki & Shampine's 3(2) pair (Appl. Math. Lett. 2 (1989) 321-325), FSAL; SUNDIALS'
// ARKODE_BOGACKI_SHAMPINE_4_2_3.
InnerRkTable Bs32() {
  InnerRkTable t;
  t.name = "bs32";
  t.order = 3;
  t.embedding_order = 2;
  t.stages = 4;
  t.fsal = true;
  t.c = {0.0, 0.5, 0.75, 1.0};
  t.A[1][0] = 0.5;
  t.A[2][1] = 0.75;
  t.A[3][0] = 2.0 / 9.0;
  t.A[3][1] = 1.0 / 3.0;
  t.A[3][2] = 4.0 / 9.0;
  t.b = {2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0};
  t.bhat = {7.0 / 24.0, 0.25, 1.0 / 3.0, 0.125};
  return t;
}

// SUNDIALS 7.x's default order-2 ERK table (ERKSTEP_DEFAULT_2 = ARKODE_RALSTON_3_1_2,
// arkode_butcher_erk.def; Ralston, Math. Comp. 16 (1962) 431-437): Ralston's 2-stage
// method made FSAL by a third stage at c = 1 (A's last row = b), with the embedding
// d = (5/37, 2/3, 22/111) of order 1.
InnerRkTable Ralston21() {
  InnerRkTable t;
  t.name = "ralston21";
  t.order = 2;
  t.embedding_order = 1;
  t.stages = 3;
  t.fsal = true;
  t.c = {0.0, 2.0 / 3.0, 1.0};
  t.A[1][0] = 2.0 / 3.0;
  t.A[2][0] = 0.25;
  t.A[2][1] = 0.75;
  t.b = {0.25, 0.75, 0.0};
  t.bhat = {5.0 / 37.0, 2.0 / 3.0, 22.0 / 111.0};
  return t;
}

// SUNDIALS 7.x's default order-4 ERK table (ERKSTEP_DEFAULT_4 =
// ARKODE_SOFRONIOU_SPALETTA_5_3_4; Sofroniou & Spaletta, Optim. Methods Softw. 19
// (2004) 381-400): 4 stages and a fifth at c = 1 for the FSAL embedding of order 3.
InnerRkTable Ss43() {
  InnerRkTable t;
  t.name = "ss43";
  t.order = 4;
  t.embedding_order = 3;
  t.stages = 5;
  t.fsal = true;
  t.c = {0.0, 0.4, 0.6, 1.0, 1.0};
  t.A[1][0] = 0.4;
  t.A[2][0] = -3.0 / 20.0;
  t.A[2][1] = 0.75;
  t.A[3][0] = 19.0 / 44.0;
  t.A[3][1] = -15.0 / 44.0;
  t.A[3][2] = 10.0 / 11.0;
  t.b = {11.0 / 72.0, 25.0 / 72.0, 25.0 / 72.0, 11.0 / 72.0, 0.0};
  for (int j = 0; j < 4; ++j) t.A[4][j] = t.b[j];
  t.bhat = {1251515.0 / 8970912.0, 3710105.0 / 8970912.0, 2519695.0 / 8970912.0,
            61105.0 / 8970912.0, 119041.0 / 747576.0};
  return t;
}

// Dormand & Prince's 5(4) pair (J. Comput. Appl. Math. 6 (1980) 19-26), FSAL; SUNDIALS'
// ARKODE_DORMAND_PRINCE_7_4_5.
InnerRkTable Dp54() {
  InnerRkTable t;
  t.name = "dp54";
  t.order = 5;
  t.embedding_order = 4;
  t.stages = 7;
  t.fsal = true;
  t.c = {0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0};
  t.A[1][0] = 0.2;
  t.A[2][0] = 3.0 / 40.0;
  t.A[2][1] = 9.0 / 40.0;
  t.A[3][0] = 44.0 / 45.0;
  t.A[3][1] = -56.0 / 15.0;
  t.A[3][2] = 32.0 / 9.0;
  t.A[4][0] = 19372.0 / 6561.0;
  t.A[4][1] = -25360.0 / 2187.0;
  t.A[4][2] = 64448.0 / 6561.0;
  t.A[4][3] = -212.0 / 729.0;
  t.A[5][0] = 9017.0 / 3168.0;
  t.A[5][1] = -355.0 / 33.0;
  t.A[5][2] = 46732.0 / 5247.0;
  t.A[5][3] = 49.0 / 176.0;
  t.A[5][4] = -5103.0 / 18656.0;
  t.b = {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0};
  for (int j = 0; j < 6; ++j) t.A[6][j] = t.b[j];
  t.bhat = {5179.0 / 57600.0,     0.0,           7571.0 / 16695.0, 393.0 / 640.0,
            -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0};
  return t;
}

// Kennedy & Carpenter's ESDIRK 3(2) of ARK3(2)4L[2]SA (Appl. Numer. Math. 44 (2003)
// 139-181): L-stable, stiffly accurate (A's last row = b, so the solution is the last
// stage and its derivative the next step's first, explicit, stage), gamma = 0.4358665...;
// SUNDIALS 6.4.1's ARKODE_ARK324L2SA_DIRK_4_2_3 to the last digit.
InnerRkTable Esdirk32() {
  InnerRkTable t;
  t.name = "esdirk32";
  t.order = 3;
  t.embedding_order = 2;
  t.stages = 4;
  t.fsal = true;
  t.implicit = true;
  const double g = 0.435866521508459;
  t.c = {0.0, 0.87173304301691801, 0.59999999999999998, 1.0};
  t.A[1] = {g, g};
  t.A[2] = {0.25764824606642722, -0.093514767574886248, g};
  t.A[3] = {0.18764102434672383, -0.59529747357695495, 0.97178992772177208, g};
  t.b = t.A[3];
  t.bhat = {0.21474028622338914, -0.4851622638849391, 0.86872500252038753, 0.40169697514116243};
  return t;
}

// The ESDIRK 4(3) of Kennedy & Carpenter's ARK4(3)6L[2]SA (same paper): L-stable,
// stiffly accurate, gamma = 1/4; SUNDIALS 6.4.1's ARKODE_ARK436L2SA_DIRK_6_3_4.
InnerRkTable Esdirk43() {
  InnerRkTable t;
  t.name = "esdirk43";
  t.order = 4;
  t.embedding_order = 3;
  t.stages = 6;
  t.fsal = true;
  t.implicit = true;
  t.c = {0.0, 0.5, 0.33200000000000002, 0.62, 0.84999999999999998, 1.0};
  t.A[1] = {0.25, 0.25};
  t.A[2] = {0.13777600000000001, -0.055775999999999999, 0.25};
  t.A[3] = {0.14463686602698217, -0.22393190761334475, 0.44929504158636258, 0.25};
  t.A[4] = {0.098258783283564771, -0.59154424281967044, 0.81012105382829958,
            0.28316440570780599,  0.25};
  t.A[5] = {0.15791629516167136, 0.0, 0.18675894052400077, 0.68056529530933463,
            -0.27524053099500667, 0.25};
  t.b = t.A[5];
  t.bhat = {0.15471180076321217, 0.0,  0.18920519166068023, 0.70204537122892186,
            -0.31918739906357912, 0.27322503541076487};
  return t;
}

std::string StripPrefix(std::string s) {
  for (const char* prefix : {"ARKODE_", "MRI_GARK_"})
    if (s.rfind(prefix, 0) == 0) s = s.substr(std::string(prefix).size());
  return s;
}

}  // namespace

const std::vector<MriGarkCoupling>& MriGarkCouplings() {
  static const std::vector<MriGarkCoupling> couplings = {Erk22b(), Erk33a(), Erk45a()};
  return couplings;
}

const std::vector<InnerRkTable>& InnerRkTables() {
  static const std::vector<InnerRkTable> tables = {
      Rk3(), Rk4(), Ralston21(), Bs32(), Ss43(), Dp54(), Esdirk32(), Esdirk43()};
  return tables;
}

const std::vector<MriGarkCoupling>& MerkAndStageRestartCouplings() {
  static const std::vector<MriGarkCoupling> couplings = {Merk21(), Merk32(), Merk43(), Merk54(),
                                                         Sr21(),   Sr32(),   Sr43()};
  return couplings;
}

const MriGarkCoupling* FindMriGarkCoupling(const std::string& name) {
  const std::string bare = StripPrefix(name);
  for (const auto* family : {&MriGarkCouplings(), &MerkAndStageRestartCouplings()})
    for (const auto& c : *family)
      if (c.name == bare) return &c;
  return nullptr;
}

const InnerRkTable* FindInnerRkTable(const std::string& name) {
  for (const auto& t : InnerRkTables())
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace quadmr
