#pragma once
// phi1 of a small dense matrix, for the exponential fast step of the mr-euler family
// (SPEC 2, fast_step = "exponential"):
//   phi1(Z) = sum_k Z^k / (k + 1)! = Z^-1 (e^Z - I)   (the limit where Z is singular),
// read off the exponential of the augmented matrix (Higham, "Functions of Matrices",
// SIAM 2008, section 10.7.4; Al-Mohy & Higham, SIMAX 2011):
//   exp([[Z, I], [0, 0]]) = [[e^Z, phi1(Z)], [0, I]],
// which needs no inverse of Z (Z = h J_FF may be singular or ill conditioned).  The
// exponential is Higham's scaling and squaring with the [7/7] Pade approximant
// (Higham, SIMAX 26 (2005) 1179-1193): s = max(0, ceil(log2(||M||_1 / theta_7))) with
// theta_7 = 0.9504178996162932, so that the approximant's backward error is below the
// unit round-off; r(M / 2^s) = (V - U)^-1 (V + U), U = A (b7 A^6 + b5 A^4 + b3 A^2 + b1 I),
// V = b6 A^6 + b4 A^4 + b2 A^2 + b0 I; then squared s times.
// All work space is sized once, at construction (SPEC 2: a hand-written integrator
// allocates nothing per step); Compute allocates nothing at the sizes it serves (the
// products and the LU of Eigen take their blocking buffers off the stack there).

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

namespace quadmr {

class Phi1 {
 public:
  explicit Phi1(int n)
      : n_(n), m_(2 * n, 2 * n), a2_(2 * n, 2 * n), a4_(2 * n, 2 * n), a6_(2 * n, 2 * n),
        u_(2 * n, 2 * n), v_(2 * n, 2 * n), t_(2 * n, 2 * n), r_(2 * n, 2 * n), lu_(2 * n) {}

  int size() const { return n_; }

  // phi1(Z) for the n x n matrix Z into `out` (n x n, sized by the caller).
  template <typename In, typename Out>
  void Compute(const Eigen::MatrixBase<In>& z, Eigen::MatrixBase<Out>& out) {
    const int n = n_;
    m_.setZero();
    m_.topLeftCorner(n, n) = z;
    m_.topRightCorner(n, n).setIdentity();
    constexpr double kTheta7 = 0.9504178996162932;
    const double norm = m_.cwiseAbs().colwise().sum().maxCoeff();
    int s = 0;
    if (norm > kTheta7) s = std::max(0, static_cast<int>(std::ceil(std::log2(norm / kTheta7))));
    m_ *= std::ldexp(1.0, -s);
    // Pade [7/7] coefficients b_j = (14 - j)! 7! / (14! j! (7 - j)!), scaled by 14!/7!.
    constexpr double b[8] = {17297280.0, 8648640.0, 1995840.0, 277200.0,
                             25200.0,    1512.0,    56.0,      1.0};
    a2_.noalias() = m_ * m_;
    a4_.noalias() = a2_ * a2_;
    a6_.noalias() = a4_ * a2_;
    t_ = b[7] * a6_ + b[5] * a4_ + b[3] * a2_;
    t_.diagonal().array() += b[1];
    u_.noalias() = m_ * t_;
    v_ = b[6] * a6_ + b[4] * a4_ + b[2] * a2_;
    v_.diagonal().array() += b[0];
    t_ = v_ - u_;  // denominator
    v_ += u_;      // numerator
    lu_.compute(t_);
    r_ = lu_.solve(v_);
    for (int k = 0; k < s; ++k) {
      t_.noalias() = r_ * r_;
      r_.swap(t_);
    }
    out = r_.topRightCorner(n, n);
  }

 private:
  int n_;
  Eigen::MatrixXd m_, a2_, a4_, a6_, u_, v_, t_, r_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

// phi1(z) = (e^z - 1) / z of a scalar, phi1(0) = 1.  expm1 is accurate to an ulp or
// so at every z (no cancellation as z -> 0, where e^z - 1 in two steps loses all
// digits), and the quotient adds half an ulp: phi1(z) = 1 + z/2 + z^2/6 + ... is met to
// about 2 ulps near 0, and -1/z (1 - e^z) for large negative z without overflow.
inline double Phi1Scalar(double z) { return z == 0.0 ? 1.0 : std::expm1(z) / z; }

// h phi1(h J) of an n x n matrix J of known sparsity, computed per block: the
// exponential fast step's matrix (methods/multirate_euler.h).  The pattern (true where
// an entry of J can be non-zero) splits the indices into the connected components of
// its graph (i ~ j when J_ij or J_ji can be non-zero); after the permutation that groups
// them J is block diagonal, and so is every function of it:
//   phi1(h J) = P blockdiag(phi1(h J_11), ..., phi1(h J_kk)) P^T,
// the same matrix as the dense phi1 of the whole, mathematically.  A block of one index
// takes Phi1Scalar (a diagonal J: phi1 elementwise), a larger block the dense Pade
// scaling and squaring of Phi1 at its own size; only a J whose pattern is connected
// pays the dense phi1 of the whole.  Compute reuses the last result when h and the
// blocks' entries are bitwise those it was computed from (a fast group linear in its own
// states has a constant J_FF: the rotor lags' -1/tau_m), so the result is bitwise what a
// recomputation gives.  Work space is sized at construction; Compute and Apply allocate
// nothing.
class StructuredPhi1 {
 public:
  enum class Structure { kDiagonal, kBlockDiagonal, kDense };
  using Pattern = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;

  // `pattern` is n x n.  dense = true: one block of all n indices whatever the pattern,
  // and reuse = false: phi1 evaluated at every Compute (together: the dense path of the
  // first implementation, kept as the reference the structured one is tested and
  // benchmarked against).
  explicit StructuredPhi1(const Pattern& pattern, bool dense = false, bool reuse = true)
      : n_(static_cast<int>(pattern.rows())), reuse_(reuse) {
    std::vector<int> root(static_cast<size_t>(n_));
    std::iota(root.begin(), root.end(), 0);
    auto find = [&](int i) {
      while (root[static_cast<size_t>(i)] != i) i = root[static_cast<size_t>(i)] = root[static_cast<size_t>(root[static_cast<size_t>(i)])];
      return i;
    };
    for (int j = 0; j < n_; ++j)
      for (int i = 0; i < n_; ++i)
        if (dense || pattern(i, j)) root[static_cast<size_t>(find(i))] = find(j);
    std::vector<std::vector<int>> groups(static_cast<size_t>(n_));
    for (int i = 0; i < n_; ++i) groups[static_cast<size_t>(find(i))].push_back(i);  // increasing
    std::sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) {
      return !a.empty() && (b.empty() || a.front() < b.front());
    });
    for (auto& g : groups) {
      if (g.empty()) continue;
      if (g.size() == 1) {
        scalar_.push_back(g.front());
        continue;
      }
      const int b = static_cast<int>(g.size());
      blocks_.push_back(Block{std::move(g), Phi1(b), Eigen::MatrixXd::Zero(b, b),
                              Eigen::MatrixXd::Zero(b, b), Eigen::MatrixXd::Zero(b, b),
                              Eigen::VectorXd::Zero(b), Eigen::VectorXd::Zero(b)});
    }
    scalar_phi_.setZero(static_cast<Eigen::Index>(scalar_.size()));
    scalar_last_.setZero(static_cast<Eigen::Index>(scalar_.size()));
  }

  int size() const { return n_; }
  Structure structure() const {
    if (blocks_.empty()) return Structure::kDiagonal;
    if (blocks_.size() == 1 && scalar_.empty()) return Structure::kDense;
    return Structure::kBlockDiagonal;
  }
  // The blocks of more than one index (each its indices, increasing) and the number of
  // one-index blocks.
  std::vector<std::vector<int>> blocks() const {
    std::vector<std::vector<int>> out;
    for (const Block& b : blocks_) out.push_back(b.index);
    return out;
  }
  int scalar_count() const { return static_cast<int>(scalar_.size()); }
  // How many Compute calls evaluated phi1 (the others reused the last result).
  long evaluations() const { return evaluations_; }

  // h phi1(h J) for the n x n matrix J; only the entries inside the blocks are read.
  template <typename Derived>
  void Compute(const Eigen::MatrixBase<Derived>& jac, double h) {
    if (reuse_ && valid_ && SameBits(h, h_) && SameEntries(jac)) return;
    valid_ = true;
    h_ = h;
    ++evaluations_;
    for (size_t a = 0; a < scalar_.size(); ++a) {
      const int i = scalar_[a];
      const auto e = static_cast<Eigen::Index>(a);
      scalar_last_[e] = jac(i, i);
      scalar_phi_[e] = h * Phi1Scalar(h * jac(i, i));
    }
    for (Block& b : blocks_) {
      const int nb = static_cast<int>(b.index.size());
      for (int c = 0; c < nb; ++c)
        for (int r = 0; r < nb; ++r) b.last(r, c) = jac(b.index[static_cast<size_t>(r)], b.index[static_cast<size_t>(c)]);
      b.z = h * b.last;
      b.phi1.Compute(b.z, b.phi);
      b.phi *= h;
    }
  }

  // w[index[a]] += (h phi1(h J) f)[a], a = 0 .. n-1, where f[a] = f_full[index[a]]: the
  // exponential fast step's update of the fast entries of a whole state, read from and
  // written into whole-state vectors without gathering f or scattering the product
  // (one multiply-add per fast entry on a diagonal J; a block gathers its own entries).
  // The same operations as Apply and the sum, so bit for bit their result.
  template <typename In, typename Out>
  void AddAppliedAt(const std::vector<int>& index, const Eigen::MatrixBase<In>& f_full,
                    Eigen::MatrixBase<Out>& w) {
    for (size_t a = 0; a < scalar_.size(); ++a) {
      const int i = index[static_cast<size_t>(scalar_[a])];
      w[i] += scalar_phi_[static_cast<Eigen::Index>(a)] * f_full[i];
    }
    for (Block& b : blocks_) {
      const int nb = static_cast<int>(b.index.size());
      for (int r = 0; r < nb; ++r) b.f[r] = f_full[index[static_cast<size_t>(b.index[static_cast<size_t>(r)])]];
      b.out.noalias() = b.phi * b.f;
      for (int r = 0; r < nb; ++r) w[index[static_cast<size_t>(b.index[static_cast<size_t>(r)])]] += b.out[r];
    }
  }

  // out = h phi1(h J) f for n-vectors f and out (distinct), with the last Compute's J, h.
  template <typename In, typename Out>
  void Apply(const Eigen::MatrixBase<In>& f, Eigen::MatrixBase<Out>& out) {
    for (size_t a = 0; a < scalar_.size(); ++a)
      out[scalar_[a]] = scalar_phi_[static_cast<Eigen::Index>(a)] * f[scalar_[a]];
    for (Block& b : blocks_) {
      const int nb = static_cast<int>(b.index.size());
      for (int r = 0; r < nb; ++r) b.f[r] = f[b.index[static_cast<size_t>(r)]];
      b.out.noalias() = b.phi * b.f;
      for (int r = 0; r < nb; ++r) out[b.index[static_cast<size_t>(r)]] = b.out[r];
    }
  }

 private:
  struct Block {
    std::vector<int> index;
    Phi1 phi1;
    Eigen::MatrixXd last, z, phi;  // J's block as last computed, h J, h phi1(h J)
    Eigen::VectorXd f, out;
  };
  static bool SameBits(double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  }
  template <typename Derived>
  bool SameEntries(const Eigen::MatrixBase<Derived>& jac) const {
    for (size_t a = 0; a < scalar_.size(); ++a)
      if (!SameBits(jac(scalar_[a], scalar_[a]), scalar_last_[static_cast<Eigen::Index>(a)])) return false;
    for (const Block& b : blocks_) {
      const int nb = static_cast<int>(b.index.size());
      for (int c = 0; c < nb; ++c)
        for (int r = 0; r < nb; ++r)
          if (!SameBits(jac(b.index[static_cast<size_t>(r)], b.index[static_cast<size_t>(c)]), b.last(r, c))) return false;
    }
    return true;
  }

  int n_;
  bool reuse_;
  std::vector<int> scalar_;                    // the one-index blocks
  Eigen::VectorXd scalar_phi_, scalar_last_;   // their h phi1(h J_ii), J_ii as last computed
  std::vector<Block> blocks_;
  bool valid_ = false;
  double h_ = 0.0;
  long evaluations_ = 0;
};

}  // namespace quadmr
