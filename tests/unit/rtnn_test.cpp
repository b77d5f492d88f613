// The RTNN core (blocks/neural/rtnn.h): BP against finite differences, the projection, momentum,
// and the weight generator against published test vectors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "neural/rtnn.h"

namespace blockflow::blocks::rtnn {
namespace {

struct Buffers {
  explicit Buffers(const Shape& s) : net(Net::size(s)), scratch(Scratch::size(s)) {}
  std::vector<double> net, scratch;
};

// f(W) = ½‖T − tanh(C tanh(J ⊙ Xp + B Up))‖², the one-step-truncated loss.
double loss(const Net& n, const Eigen::VectorXd& Xp, const Eigen::VectorXd& Up, const Eigen::VectorXd& T) {
  const Eigen::VectorXd X = n.J.cwiseProduct(Xp) + n.B * Up;
  const Eigen::VectorXd Y = (n.C * X.array().tanh().matrix()).array().tanh();
  return 0.5 * (T - Y).squaredNorm();
}

double rel_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

// The corrections of eqs. (6)–(9) are minus the gradient of the truncated loss: each weight
// perturbed by ±h, with h = 1e-6 (central differences: error ~h² f''' plus ~ε f / h, both far below
// 1e-6 of gradients of order 0.01–1 here).
TEST(Rtnn, BackpropEqualsFiniteDifferenceGradient) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (const Shape shape : {Shape{1, 5, 1}, Shape{5, 5, 1}, Shape{3, 4, 2}}) {
    Buffers buf(shape);
    Net net(buf.net.data(), shape);
    for (auto& v : buf.net) v = U(rng);
    net.J *= 0.9;
    Eigen::VectorXd Xp(shape.N), Up(shape.M), T(shape.L);
    for (auto* v : {&Xp, &Up, &T})
      for (int i = 0; i < v->size(); ++i) (*v)(i) = U(rng);
    Scratch s(buf.scratch.data(), shape);
    const Eigen::VectorXd X = net.J.cwiseProduct(Xp) + net.B * Up;
    forward(net, X, s);
    s.E = T - s.Y;
    backprop(net, Xp, Up, s);

    const double h = 1e-6;
    auto fd = [&](double& w) {
      const double w0 = w;
      w = w0 + h;
      const double fp = loss(net, Xp, Up, T);
      w = w0 - h;
      const double fm = loss(net, Xp, Up, T);
      w = w0;
      return -(fp - fm) / (2 * h);
    };
    Eigen::VectorXd gJ(shape.N);
    Eigen::MatrixXd gB(shape.N, shape.M), gC(shape.L, shape.N);
    for (int n = 0; n < shape.N; ++n) gJ(n) = fd(net.J(n));
    for (int n = 0; n < shape.N; ++n)
      for (int m = 0; m < shape.M; ++m) gB(n, m) = fd(net.B(n, m));
    for (int l = 0; l < shape.L; ++l)
      for (int n = 0; n < shape.N; ++n) gC(l, n) = fd(net.C(l, n));
    EXPECT_LT(rel_error(s.nJ, gJ), 1e-6) << "M, N, L = " << shape.M << shape.N << shape.L;
    EXPECT_LT(rel_error(s.nB, gB), 1e-6);
    EXPECT_LT(rel_error(s.nC, gC), 1e-6);
    // R is the gradient with respect to the state X(k): the identifier's correction direction.
    Eigen::VectorXd gX(shape.N);
    for (int n = 0; n < shape.N; ++n) {
      Eigen::VectorXd Xh = X;
      Xh(n) += h;
      const double fp = 0.5 * (T - (net.C * Xh.array().tanh().matrix()).array().tanh().matrix()).squaredNorm();
      Xh(n) -= 2 * h;
      const double fm = 0.5 * (T - (net.C * Xh.array().tanh().matrix()).array().tanh().matrix()).squaredNorm();
      gX(n) = -(fp - fm) / (2 * h);
    }
    EXPECT_LT(rel_error(s.R, gX), 1e-6);
  }
}

// Eq. (5) with the raw previous correction as momentum, then |J| clipped to J_max.
TEST(Rtnn, ApplyUsesRawMomentumAndProjectsJ) {
  const Shape shape{1, 2, 1};
  Buffers buf(shape);
  Net net(buf.net.data(), shape);
  Scratch s(buf.scratch.data(), shape);
  net.J << 0.5, 0.998;
  net.B << 0.1, 0.2;
  net.C << 0.3, 0.4;
  net.dJ << 1.0, 1.0;
  net.dB << -1.0, 2.0;
  net.dC << 0.5, 0.0;
  s.nJ << 2.0, 3.0;
  s.nB << 1.0, 1.0;
  s.nC << -1.0, 4.0;
  apply(net, s, 0.1, 0.01, 0.999);
  EXPECT_DOUBLE_EQ(net.J(0), 0.5 + 0.1 * 2.0 + 0.01 * 1.0);
  EXPECT_EQ(net.J(1), 0.999);  // 0.998 + 0.31 projected
  EXPECT_DOUBLE_EQ(net.B(0), 0.1 + 0.1 * 1.0 + 0.01 * -1.0);
  EXPECT_DOUBLE_EQ(net.B(1), 0.2 + 0.1 * 1.0 + 0.01 * 2.0);
  EXPECT_DOUBLE_EQ(net.C(0), 0.3 + 0.1 * -1.0 + 0.01 * 0.5);
  EXPECT_DOUBLE_EQ(net.C(1), 0.4 + 0.1 * 4.0);
  // the memory is the raw correction, not the applied step
  EXPECT_EQ(net.dJ(1), 3.0);
  EXPECT_EQ(net.dC(1), 4.0);
  s.nJ << -500.0, 0.0;
  apply(net, s, 0.1, 0.0, 0.999);
  EXPECT_EQ(net.J(0), -0.999);
}

// SplitMix64 from state 0 gives 0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4 (Vigna's reference
// code); FNV-1a-64 of "" is its offset basis and of "a" is 0xAF63DC4C8601EC8C. A seed equal to
// the stream's hash therefore starts the generator at state 0.
TEST(Rtnn, WeightGeneratorIsSplitMix64SeededWithFnv1a) {
  WeightGenerator a(0xcbf29ce484222325ull, "");
  EXPECT_EQ(a.uniform(0.0, 1.0), static_cast<double>(0xE220A8397B1DCDAFull >> 11) * 0x1.0p-53);
  EXPECT_EQ(a.uniform(0.0, 1.0), static_cast<double>(0x6E789E6AA1B965F4ull >> 11) * 0x1.0p-53);
  WeightGenerator b(0xAF63DC4C8601EC8Cull, "a");
  EXPECT_EQ(b.uniform(2.0, 4.0), 2.0 + 2.0 * static_cast<double>(0xE220A8397B1DCDAFull >> 11) * 0x1.0p-53);
  WeightGenerator c(1, "id1"), d(1, "id2"), e(1, "id1");
  const double c0 = c.uniform(0, 1);
  EXPECT_NE(c0, d.uniform(0, 1));
  EXPECT_EQ(c0, e.uniform(0, 1));
}

TEST(Rtnn, DrawOrderIsJThenBRowsThenCRows) {
  const Shape shape{2, 3, 1};
  Buffers buf(shape);
  Net net(buf.net.data(), shape);
  WeightGenerator g(5, "x"), ref(5, "x");
  draw(net, shape, g, {0.0, 0.5, -1.0, 1.0, 2.0, 3.0});
  for (int n = 0; n < 3; ++n) EXPECT_EQ(net.J(n), ref.uniform(0.0, 0.5));
  for (int n = 0; n < 3; ++n)
    for (int m = 0; m < 2; ++m) EXPECT_EQ(net.B(n, m), ref.uniform(-1.0, 1.0));
  for (int n = 0; n < 3; ++n) EXPECT_EQ(net.C(0, n), ref.uniform(2.0, 3.0));
  EXPECT_EQ(net.dB.norm(), 0.0);
}

}  // namespace
}  // namespace blockflow::blocks::rtnn
