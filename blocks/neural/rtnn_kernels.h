#pragma once
// The RTNN arithmetic of rtnn.h as templates over the network's sizes, so that a block can run
// a copy compiled for its size: with N, M and L known to the compiler every loop below is
// unrolled into straight code, which for the paper's networks (N = 5) costs a fraction of the
// same loops with run-time bounds. Each size is a template argument when > 0, read from the
// Shape at run time when 0; Dims<0, 0, 0> is the generic code every shape can run.
//
// Every kernel performs the same operations in the same order whatever the Dims, so a
// specialised copy and the generic one give the same numbers to the bit
// (tests/unit/rtnn_kernels_test.cpp checks it through the blocks). That holds as long as the
// compiler may not contract a * b + c into a fused multiply-add in one copy and not in the other:
// the build sets -ffp-contract=off (CMakeLists.txt).
//
// A network's numbers (a Net, rtnn.h) are one flat array: J (N), B (N×M), C (L×N), then the
// previous raw corrections dJ, dB, dC; matrices column-major, C(l, n) = C[l + L n],
// B(n, m) = B[n + N m].
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>

#include "neural/rtnn.h"

namespace blockflow::blocks::rtnn {

template <int kN, int kM, int kL>
struct Dims {
  explicit Dims(const Shape& s) : shape(s) {}
  int N() const {
    if constexpr (kN > 0) return kN;
    else return shape.N;
  }
  int M() const {
    if constexpr (kM > 0) return kM;
    else return shape.M;
  }
  int L() const {
    if constexpr (kL > 0) return kL;
    else return shape.L;
  }
  int weights() const { return N() + N() * M() + L() * N(); }
  int net_size() const { return 2 * weights(); }
  // Offsets in a Net array.
  int B() const { return N(); }
  int C() const { return N() + N() * M(); }
  int dW() const { return weights(); }
  Shape shape;
};
using GenericDims = Dims<0, 0, 0>;

// Where one forward and backward pass keeps its values in a block's work array, from offset
// `at`: Z (N), Y (L), E (L), δ (L), R (N), the corrections nW (weights()).
template <class D>
struct PassScratch {
  D d;
  int at;
  int Z() const { return at; }
  int Y() const { return Z() + d.N(); }
  int E() const { return Y() + d.L(); }
  int delta() const { return E() + d.L(); }
  int R() const { return delta() + d.L(); }
  int nW() const { return R() + d.N(); }
  int end() const { return nW() + d.weights(); }
};

// Z = tanh(X), Y = tanh(C Z).
template <class D>
void forward_k(const D& d, const double* net, const double* X, double* Z, double* Y) {
  const int N = d.N(), L = d.L();
  const double* C = net + d.C();
  for (int n = 0; n < N; ++n) Z[n] = std::tanh(X[n]);
  for (int l = 0; l < L; ++l) {
    double acc = 0.0;
    for (int n = 0; n < N; ++n) acc += C[l + L * n] * Z[n];
    Y[l] = std::tanh(acc);
  }
}

// δ = (1 − Y²) ⊙ E and R = (1 − Z²) ⊙ (Cᵀ δ), with the C of `net`.
template <class D>
void backprop_state_k(const D& d, const double* net, const double* Z, const double* Y, const double* E, double* delta,
                      double* R) {
  const int N = d.N(), L = d.L();
  const double* C = net + d.C();
  for (int l = 0; l < L; ++l) delta[l] = (1.0 - Y[l] * Y[l]) * E[l];
  for (int n = 0; n < N; ++n) {
    double acc = 0.0;
    for (int l = 0; l < L; ++l) acc += C[l + L * n] * delta[l];
    R[n] = acc * (1.0 - Z[n] * Z[n]);
  }
}

// The corrections of eqs. (6)–(9) times `scale`, laid out as the weights: nW = [nJ, nB, nC].
template <class D>
void corrections_k(const D& d, const double* Z, const double* delta, const double* R, const double* Xp,
                   const double* Up, double scale, double* nW) {
  const int N = d.N(), M = d.M(), L = d.L();
  double* nJ = nW;
  double* nB = nW + d.B();
  double* nC = nW + d.C();
  for (int n = 0; n < N; ++n)
    for (int l = 0; l < L; ++l) nC[l + L * n] = delta[l] * Z[n];
  for (int n = 0; n < N; ++n) nJ[n] = R[n] * Xp[n];
  for (int m = 0; m < M; ++m)
    for (int n = 0; n < N; ++n) nB[n + N * m] = R[n] * Up[m];
  if (scale != 1.0) {
    for (int i = 0; i < L * N; ++i) nC[i] *= scale;
    for (int i = 0; i < N; ++i) nJ[i] *= scale;
    for (int i = 0; i < N * M; ++i) nB[i] *= scale;
  }
}

// Eq. (5) from the network `from` into `to` (which may be the same array): W + η nW + α dW,
// the raw corrections nW becoming the momentum memory, then |J_i| ≤ J_max.
template <class D>
void apply_k(const D& d, const double* from, double* to, const double* nW, double eta, double alpha, double J_max) {
  const int count = d.weights(), N = d.N();
  const double* W = from;
  const double* dW = from + d.dW();
  double* W1 = to;
  double* dW1 = to + d.dW();
  for (int i = 0; i < count; ++i) {
    const double n = nW[i];
    W1[i] = W[i] + (eta * n + alpha * dW[i]);
    dW1[i] = n;
  }
  for (int n = 0; n < N; ++n) W1[n] = std::min(std::max(W1[n], -J_max), J_max);
}

// One learning step of eqs. (5)–(9) from the network `from` into `to`, with the error E at the
// forward values Z, Y that X(k−1) = Xp, U(k−1) = Up produced: δ and R (with `from`'s C) into
// delta, R; the corrections times `scale` into nW (weights() values); the new net into `to`.
template <class D>
void learn_k(const D& d, const double* from, double* to, const double* Z, const double* Y, const double* E,
             const double* Xp, const double* Up, double scale, double eta, double alpha, double J_max, double* delta,
             double* R, double* nW) {
  backprop_state_k(d, from, Z, Y, E, delta, R);
  corrections_k(d, Z, delta, R, Xp, Up, scale, nW);
  apply_k(d, from, to, nW, eta, alpha, J_max);
}

// Eq. (1), one step: Xp = X, Up = U, X = J ⊙ Xp + B U.
template <class D>
void advance_k(const D& d, const double* net, double* X, double* Xp, const double* U, double* Up) {
  const int N = d.N(), M = d.M();
  const double* J = net;
  const double* B = net + d.B();
  for (int m = 0; m < M; ++m) Up[m] = U[m];
  for (int n = 0; n < N; ++n) {
    Xp[n] = X[n];
    double acc = 0.0;
    for (int m = 0; m < M; ++m) acc += B[n + N * m] * Up[m];
    X[n] = J[n] * Xp[n] + acc;
  }
}

// The sizes the blocks carry a specialised copy for: one output (L = 1), N = 1 … 8 states, and
// one input (M = 1: a SISO identifier, a feedforward controller) or as many inputs as states
// (M = N: a feedback controller fed an identifier's state). Any other shape runs GenericDims.
inline constexpr int kMaxSpecialisedN = 8;
inline bool specialised(const Shape& s) {
  return s.L == 1 && s.N >= 1 && s.N <= kMaxSpecialisedN && (s.M == 1 || s.M == s.N);
}

// Kernel<D>::value (a pointer, a table of pointers) for the Dims that serve `s`: a specialised
// one when specialised(s) and `allow_specialised`, GenericDims otherwise.
template <template <class> class Kernel>
auto pick_kernel(const Shape& s, bool allow_specialised) {
  using Value = std::remove_cv_t<decltype(Kernel<GenericDims>::value)>;
  Value chosen = Kernel<GenericDims>::value;
  if (!allow_specialised || !specialised(s)) return chosen;
  auto try_n = [&]<int N>(std::integral_constant<int, N>) {
    if (s.N != N) return;
    chosen = s.M == 1 ? Kernel<Dims<N, 1, 1>>::value : Kernel<Dims<N, N, 1>>::value;
  };
  [&]<int... I>(std::integer_sequence<int, I...>) {
    (try_n(std::integral_constant<int, I + 1>{}), ...);
  }(std::make_integer_sequence<int, kMaxSpecialisedN>{});
  return chosen;
}

}  // namespace blockflow::blocks::rtnn
