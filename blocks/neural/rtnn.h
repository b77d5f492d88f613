#pragma once
// The RTNN core shared by the identifier and the controllers (SPEC §S5–S6): a diagonal recurrent
// network with one tanh hidden layer and tanh outputs, trained online by one-step-truncated
// backpropagation with momentum.
//
//   X(k+1) = J ⊙ X(k) + B U(k)            J ∈ R^N (diagonal), B ∈ R^{N×M}        (1)
//   Z(k)   = tanh(X(k)),  Y(k) = tanh(C Z(k))                 C ∈ R^{L×N}        (2)(3)
//   |J_i| ≤ J_max < 1 after every update (projection)                            (4)
//
//   E = T − Y;  δ = (1 − Y²) ⊙ E;  ΔC = δ Zᵀ;  R = (1 − Z²) ⊙ (Cᵀ δ)    (C before the update)
//   ΔJ = R ⊙ X(k−1);  ΔB = R U(k−1)ᵀ                                             (6)–(9)
//   W ← W + η ΔW(k) + α ΔW(k−1),  W ∈ {C, J, B},  ΔW(k−1) the raw previous correction   (5)
//
// ΔW is minus the gradient of ½‖T − Y(k)‖² with respect to W, X(k−1) and U(k−1) held fixed
// (the one-step truncation), which tests/unit/rtnn_test.cpp checks by finite differences.
//
// The numbers of one network live in a flat array (a block's discrete state, or its work copy),
// laid out as below, matrices column-major. Nothing here allocates.
#include <Eigen/Dense>
#include <cstdint>
#include <filesystem>
#include <string>

#include "blockflow/params.h"
#include "kernels/rtnn_kernel.h"

namespace blockflow::blocks::rtnn {

// Shape (M inputs, N states, L outputs) is in kernels/rtnn_kernel.h.

using Vec = Eigen::Map<Eigen::VectorXd>;
using Mat = Eigen::Map<Eigen::MatrixXd>;
using CVec = Eigen::Map<const Eigen::VectorXd>;

// Weights J, B, C followed by the previous raw corrections dJ, dB, dC: 2·weights() values.
struct Net {
  Net(double* p, const Shape& s)
      : J(p, s.N),
        B(p + s.N, s.N, s.M),
        C(p + s.N + s.N * s.M, s.L, s.N),
        dJ(p + s.weights(), s.N),
        dB(p + s.weights() + s.N, s.N, s.M),
        dC(p + s.weights() + s.N + s.N * s.M, s.L, s.N) {}
  static int size(const Shape& s) { return 2 * s.weights(); }
  Vec J;
  Mat B, C;
  Vec dJ;
  Mat dB, dC;
};

// Scratch for one forward and backward pass: Z (N), Y (L), E (L), δ (L), R (N), and a new
// correction nJ, nB, nC (weights()) — the layout kernels/rtnn_kernel.h's PassScratch defines, which
// the blocks' work areas embed.
struct Scratch {
  Scratch(double* p, const Shape& s);
  static int size(const Shape& s);
  Vec Z, Y, E, delta, R, nJ;
  Mat nB, nC;
};

// Z = tanh(X), Y = tanh(C Z).
void forward(const Net& net, const Eigen::Ref<const Eigen::VectorXd>& X, Scratch& s);

// From the forward values in s (Z, Y) and the error s.E = T − Y: δ and R (R uses C as it is
// now, before any update).
void backprop_state(const Net& net, Scratch& s);

// backprop_state, then the corrections of eqs. (6)–(9), times `scale` (a fuzzy rule weight),
// into s.nC, s.nJ, s.nB.
void backprop(const Net& net, const Eigen::Ref<const Eigen::VectorXd>& X_prev,
              const Eigen::Ref<const Eigen::VectorXd>& U_prev, Scratch& s, double scale = 1.0);

// Eq. (5) with the corrections in s, then the projection |J_i| ≤ J_max; the raw corrections
// become the momentum memory.
void apply(Net& net, const Scratch& s, double eta, double alpha, double J_max);

// Eq. (1), one step: X_prev = X, U_prev = U, X = J ⊙ X_prev + B U.
void advance(const Net& net, Vec& X, Vec& X_prev, const Eigen::Ref<const Eigen::VectorXd>& U, Vec& U_prev);

// --- initial weights ---

// The generator every network block seeds its initial weights with (docs/blocks.md): state
// s = seed XOR FNV-1a-64(stream); each draw is one SplitMix64 step mapped to [lo, hi) with
// 53 random bits. Specified bit for bit so that another program can reproduce the weights.
class WeightGenerator {
 public:
  WeightGenerator(std::uint64_t seed, const std::string& stream);
  double uniform(double lo, double hi);

 private:
  std::uint64_t s_;
};

struct Ranges {
  double J_lo, J_hi, B_lo, B_hi, C_lo, C_hi;
};

// Draws J (N), B (N×M, row by row), C (L×N, row by row) in that order; momentum memories zero.
void draw(Net& net, const Shape& shape, WeightGenerator& gen, const Ranges& r);

// Loads "file.json#/json/pointer" (file relative to base_dir): an object {J: [N], B: [[M]×N],
// C: [[N]×L]} whose sizes must match shape. Throws ParamError(param_name) naming what is wrong.
void load(Net& net, const Shape& shape, const std::string& reference, const std::filesystem::path& base_dir,
          const std::string& param_name);

}  // namespace blockflow::blocks::rtnn
