#pragma once
// The RTNN arithmetic of rtnn.h, and the neural blocks' steps made of it (the identifier's and
// the controllers' output and update), as templates over the network's sizes, so that a block can run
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
//
// The standard library only: compiled mode pastes this file's text into the code it generates
// (docs/compiled.md), where the blocks call the same kernels with their sizes and constants
// written in. A kernel reads and writes the block's ports through an Io: in(p) and out(p), each
// the first value of port p (ContextIo over a BlockContext in rtnn_kernels.h, PtrIo here).
#include <algorithm>
#include <cmath>

namespace blockflow::blocks::rtnn {

// A network's sizes: M inputs, N states, L outputs.
struct Shape {
  int M = 1, N = 5, L = 1;
  int weights() const { return N + N * M + L * N; }
};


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

// A block's ports as pointers to their first values (compiled mode's generated code).
struct PtrIo {
  const double* inputs[3];
  double* outputs[5];
  const double* in(int p) const { return inputs[p]; }
  double* out(int p) const { return outputs[p]; }
};

// ---- the identifier (rtnn_identifier.h): what its arithmetic reads, its arrays, its steps

struct IdentifierLearning {
  Shape shape;
  double eta, alpha, J_max, eta_x;
  bool linear_prediction;
  bool has_learn;
  bool predicts;  // g or vf connected: the prediction's terms are computed only then
};

template <class D>
struct IdentifierLayout {
  explicit IdentifierLayout(const D& dims) : d(dims) {}
  D d;
  // state
  int X() const { return d.net_size(); }
  int X_prev() const { return X() + d.N(); }
  int U_prev() const { return X() + 2 * d.N(); }
  int state_size() const { return U_prev() + d.M(); }
  // work
  int X_hat() const { return d.net_size(); }
  int learnt() const { return X_hat() + d.N(); }
  PassScratch<D> pass{d, learnt() + 1};
  int Xf() const { return pass.end(); }
  int work_size() const { return Xf() + d.N(); }
};

template <class D>
struct IdentifierKernel {
  template <class Io>
  static void output(const IdentifierLearning& p, const double* xd, double* wk, const Io& io) {
    const IdentifierLayout<D> at{D(p.shape)};
    const D& d = at.d;
    const int N = d.N(), M = d.M(), L = d.L();
    double* const X_hat = wk + at.X_hat();
    double* const Z = wk + at.pass.Z();
    double* const Y = wk + at.pass.Y();
    double* const E = wk + at.pass.E();
    double* const R = wk + at.pass.R();

    const double* T = io.in(1);
    const double w = p.has_learn ? io.in(2)[0] : 1.0;
    forward_k(d, xd, xd + at.X(), Z, Y);
    double* const prediction = io.out(4);
    for (int l = 0; l < L; ++l) prediction[l] = Y[l];  // ŷ(k|k−1), before this hit's correction
    for (int l = 0; l < L; ++l) E[l] = T[l] - Y[l];
    wk[at.learnt()] = w > 0.0 ? 1.0 : 0.0;
    if (w > 0.0)  // R (for the correction) unweighted, the corrections times w
      learn_k(d, xd, wk, Z, Y, E, xd + at.X_prev(), xd + at.U_prev(), w, p.eta, p.alpha, p.J_max,
                    wk + at.pass.delta(), R, wk + at.pass.nW());
    else
      backprop_state_k(d, xd, Z, Y, E, wk + at.pass.delta(), R);
    const double* const net = w > 0.0 ? wk : xd;  // the weights from now on
    const double* const X = xd + at.X();
    for (int n = 0; n < N; ++n) X_hat[n] = X[n] + p.eta_x * R[n];  // X̂(k)
    forward_k(d, net, X_hat, Z, Y);
    double* const y = io.out(0);
    for (int l = 0; l < L; ++l) y[l] = Y[l];
    double* const x = io.out(1);
    for (int n = 0; n < N; ++n) x[n] = X_hat[n];
    if (!p.predicts) return;  // nothing reads g or vf (the direct scheme): N tanh fewer per hit
    double* const g = io.out(2);
    double* const vf = io.out(3);
    // Xf = J ⊙ X̂; vf = C f(Xf); g = C diag(f'(Xf)) B, f = tanh (tangent) or the identity (linear).
    const double* const J = net;
    const double* const B = net + d.B();
    const double* const C = net + d.C();
    double* const Xf = wk + at.Xf();
    for (int n = 0; n < N; ++n) Xf[n] = J[n] * X_hat[n];
    if (!p.linear_prediction)
      for (int n = 0; n < N; ++n) Xf[n] = std::tanh(Xf[n]);
    for (int l = 0; l < L; ++l) {
      double acc = 0.0;
      for (int n = 0; n < N; ++n) acc += C[l + L * n] * Xf[n];
      vf[l] = acc;
    }
    for (int n = 0; n < N; ++n) Xf[n] = p.linear_prediction ? 1.0 : 1.0 - Xf[n] * Xf[n];
    for (int m = 0; m < M; ++m)
      for (int l = 0; l < L; ++l) {
        double sum = 0.0;
        for (int n = 0; n < N; ++n) sum += C[l + L * n] * Xf[n] * B[n + N * m];
        g[l + L * m] = sum;
      }
  }

  template <class Io>
  static void update(const IdentifierLearning& p, const double* wk, double* xd, const Io& io) {
    const IdentifierLayout<D> at{D(p.shape)};
    const D& d = at.d;
    if (wk[at.learnt()] != 0.0) std::copy_n(wk, d.net_size(), xd);  // the weights learnt at this hit
    std::copy_n(wk + at.X_hat(), d.N(), xd + at.X());                 // X = X̂(k)
    advance_k(d, xd, xd + at.X(), xd + at.X_prev(), io.in(0), xd + at.U_prev());
  }

};
// ---- the controllers (rtnn_controller.h): what their arithmetic reads, their arrays, their steps

struct ControllerLearning {
  Shape shape;
  double eta, alpha, J_max;
  double sign;  // of the error in E: ±plant_sign
  bool has_learn;
};

template <class D>
struct ControllerLayout {
  explicit ControllerLayout(const D& dims) : d(dims) {}
  D d;
  // state
  int X() const { return d.net_size(); }
  int X1() const { return X() + d.N(); }
  int X2() const { return X() + 2 * d.N(); }
  int U1() const { return X() + 3 * d.N(); }
  int U2() const { return U1() + d.M(); }
  int w1() const { return U1() + 2 * d.M(); }
  int Z1() const { return w1() + 1; }
  int Y1() const { return Z1() + d.N(); }
  int state_size() const { return Y1() + d.L(); }
  // work
  int learnt() const { return d.net_size(); }
  PassScratch<D> pass{d, learnt() + 1};
  int work_size() const { return pass.end(); }
};

template <class D>
struct ControllerKernel {
  template <class Io>
  static void output(const ControllerLearning& p, const double* xd, double* wk, const Io& io) {
    const ControllerLayout<D> at{D(p.shape)};
    const D& d = at.d;
    const double w1 = xd[at.w1()];
    wk[at.learnt()] = w1 > 0.0 ? 1.0 : 0.0;
    if (w1 > 0.0) {
      // The snapshot of hit k−1: forward at X(k−1), with C as it still is.
      const double* e = io.in(1);
      double* E = wk + at.pass.E();
      for (int l = 0; l < d.L(); ++l) E[l] = (p.sign * w1) * e[l];
      learn_k(d, xd, wk, xd + at.Z1(), xd + at.Y1(), E, xd + at.X2(), xd + at.U2(), 1.0, p.eta, p.alpha,
                    p.J_max, wk + at.pass.delta(), wk + at.pass.R(), wk + at.pass.nW());
    }
    const double* net = w1 > 0.0 ? wk : xd;  // the weights from now on
    forward_k(d, net, xd + at.X(), wk + at.pass.Z(), wk + at.pass.Y());
    double* y = io.out(0);
    for (int l = 0; l < d.L(); ++l) y[l] = wk[at.pass.Y() + l];
  }

  template <class Io>
  static void update(const ControllerLearning& p, const double* wk, double* xd, const Io& io) {
    const ControllerLayout<D> at{D(p.shape)};
    const D& d = at.d;
    if (wk[at.learnt()] != 0.0) std::copy_n(wk, d.net_size(), xd);  // the weights learnt at this hit
    std::copy_n(xd + at.X1(), d.N(), xd + at.X2());
    std::copy_n(xd + at.U1(), d.M(), xd + at.U2());
    advance_k(d, xd, xd + at.X(), xd + at.X1(), io.in(0), xd + at.U1());
    xd[at.w1()] = p.has_learn ? io.in(2)[0] : 1.0;
    std::copy_n(wk + at.pass.Z(), d.N(), xd + at.Z1());  // output()'s forward at X(k)
    std::copy_n(wk + at.pass.Y(), d.L(), xd + at.Y1());
  }

};
}  // namespace blockflow::blocks::rtnn
