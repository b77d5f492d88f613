#include "baseline_direct.h"

#include <algorithm>
#include <cmath>

namespace blockflow::bench {

namespace {

constexpr int N = 5;  // states of every network (SPEC §S9)
using VecN = Eigen::Matrix<double, N, 1>;
using RowN = Eigen::Matrix<double, 1, N>;

// One RTNN with M inputs, N states, one output, and what its learning needs.
template <int M>
struct Rtnn {
  using VecM = Eigen::Matrix<double, M, 1>;
  using MatB = Eigen::Matrix<double, N, M>;

  VecN J;
  MatB B;
  RowN C;
  VecN X = VecN::Zero();       // X(k)
  VecN X_prev = VecN::Zero();  // X(k-1), which produced X(k) with U_prev
  VecM U_prev = VecM::Zero();  // U(k-1)
  VecN dJ_prev = VecN::Zero();  // raw corrections of the last learning step (eq. 5's ΔW(k-1))
  MatB dB_prev = MatB::Zero();
  RowN dC_prev = RowN::Zero();

  explicit Rtnn(const NetworkWeights& w) {
    for (int i = 0; i < N; ++i) J[i] = w.J[i];
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < M; ++j) B(i, j) = w.B[i * M + j];
    for (int i = 0; i < N; ++i) C[i] = w.C[i];
  }

  // eqs. (2)-(3) at the state x: Z = tanh x, Y = tanh(C Z).
  double forward(const VecN& x, VecN& Z) const {
    Z = x.array().tanh();
    return std::tanh(C.dot(Z.transpose()));
  }

  // eq. (8): R = (1 - Z²) ⊙ (Cᵀ δ), δ = (1 - Y²) E, with C as it is now.
  VecN backprop(double E, const VecN& Z, double Y, double& delta) const {
    delta = (1.0 - Y * Y) * E;
    return (1.0 - Z.array().square()).matrix().cwiseProduct(C.transpose() * delta);
  }

  // eqs. (5)-(9) for the output error E at the forward values Z, Y, with Xp = X(k-1) and
  // Up = U(k-1) that produced them; then |J| <= J_max (eq. 4). Returns R (pre-update C).
  VecN learn(double E, const VecN& Z, double Y, const VecN& Xp, const VecM& Up, double eta, double alpha,
             double J_max) {
    double delta;
    const VecN R = backprop(E, Z, Y, delta);
    const RowN dC = delta * Z.transpose();  // eq. (6)
    const VecN dJ = R.cwiseProduct(Xp);     // eq. (7), the diagonal
    const MatB dB = R * Up.transpose();     // eq. (9)
    C += eta * dC + alpha * dC_prev;
    J += eta * dJ + alpha * dJ_prev;
    B += eta * dB + alpha * dB_prev;
    dC_prev = dC;
    dJ_prev = dJ;
    dB_prev = dB;
    J = J.cwiseMax(-J_max).cwiseMin(J_max);
    return R;
  }

  // eq. (1): X(k+1) = J ⊙ X(k) + B U(k).
  void advance(const VecM& U) {
    X_prev = X;
    U_prev = U;
    X = J.cwiseProduct(X) + B * U;
  }
};

// A controller's forward values at the step it produced a control, for its learning one step
// later (SPEC §S9.3): Z(k), Y(k) and the X(k-1), U(k-1) that produced X(k).
template <int M>
struct Snapshot {
  VecN Z = VecN::Zero(), X_prev = VecN::Zero();
  Eigen::Matrix<double, M, 1> U_prev = Eigen::Matrix<double, M, 1>::Zero();
  double Y = 0.0;
};

std::uint64_t splitmix64(std::uint64_t& s) {
  s += 0x9e3779b97f4a7c15ULL;
  std::uint64_t z = s;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

NetworkWeights draw_weights(std::uint64_t seed, const std::string& stream, int n, int m, int l, Range J, Range B,
                            Range C) {
  std::uint64_t s = seed ^ fnv1a64(stream);
  auto draw = [&](Range r) { return r.lo + (r.hi - r.lo) * (static_cast<double>(splitmix64(s) >> 11) * 0x1.0p-53); };
  NetworkWeights w;
  for (int i = 0; i < n; ++i) w.J.push_back(draw(J));
  for (int i = 0; i < n * m; ++i) w.B.push_back(draw(B));
  for (int i = 0; i < l * n; ++i) w.C.push_back(draw(C));
  return w;
}

DirectWeights direct_weights_from_seed(std::uint64_t seed) {
  const Range id_J{0.9, 0.999}, id_B{-0.05, 0.05}, id_C{-0.5, 0.5};
  const Range ct_J{0.0, 0.99}, ct_B{-0.5, 0.5}, ct_C{-0.5, 0.5};
  DirectWeights w;
  w.id[0] = draw_weights(seed, "id1", N, 1, 1, id_J, id_B, id_C);
  w.id[1] = draw_weights(seed, "id2", N, 1, 1, id_J, id_B, id_C);
  w.fb[0] = w.fb[1] = draw_weights(seed, "fb1", N, N, 1, ct_J, ct_B, ct_C);
  w.ff[0] = w.ff[1] = draw_weights(seed, "ff1", N, 1, 1, ct_J, ct_B, ct_C);
  return w;
}

long long DirectSettings::steps() const { return static_cast<long long>(std::ceil(t_end / Tm - 1e-9)); }

DirectMetrics run_direct_baseline(const DirectSettings& s, const DirectWeights& w, DirectRow* rows) {
  using Vec1 = Eigen::Matrix<double, 1, 1>;
  Plant plant(s.motor, s.gear);
  std::array<Rtnn<1>, 2> id{Rtnn<1>(w.id[0]), Rtnn<1>(w.id[1])};
  std::array<Rtnn<N>, 2> fb{Rtnn<N>(w.fb[0]), Rtnn<N>(w.fb[1])};
  std::array<Rtnn<1>, 2> ff{Rtnn<1>(w.ff[0]), Rtnn<1>(w.ff[1])};
  std::array<Snapshot<N>, 2> fb_snap;  // each controller's forward values at the last step
  std::array<Snapshot<1>, 2> ff_snap;
  std::array<VecN, 2> X_hat;  // the identifiers' corrected states
  std::array<double, 2> yhat{};
  int c_prev = 0;  // the controller pair that produced u(k-1)
  double num_all = 0, den_all = 0, num_first = 0, den_first = 0, num_last = 0, den_last = 0;
  const long long n = s.steps();
  const long long first_end = static_cast<long long>(std::llround(70.0 / s.Tm));        // k < 7000
  const long long last_begin = n - static_cast<long long>(std::llround(70.0 / s.Tm));   // the last 7000
  const double h = s.Tm / s.nsub;
  for (long long k = 0; k < n; ++k) {
    const double t = sample_time(k, s.Tm);
    // 1. measurements and rules (§S8: identifier by sign y, controllers by sign r)
    const double y = plant.theta_load();
    const double r = s.amplitude * std::sin(s.frequency * t);
    const double y_n = y / s.Ys, r_n = r / s.Ys;
    const int a = y >= 0.0 ? 0 : 1, c = r >= 0.0 ? 0 : 1;
    // 2. identifiers: both forward; the active one learns (§S6); both are corrected (§S7)
    for (int m = 0; m < 2; ++m) {
      Rtnn<1>& net = id[m];
      VecN Z;
      const double Y = net.forward(net.X, Z);
      const double E = y_n - Y;
      VecN R;
      if (m == a) {
        R = net.learn(E, Z, Y, net.X_prev, net.U_prev, s.eta, s.alpha, s.J_max);
      } else {
        double delta;
        R = net.backprop(E, Z, Y, delta);
      }
      net.X += s.eta_x * R;
      X_hat[m] = net.X;
      yhat[m] = net.forward(net.X, Z);
    }
    // 3. the pair that produced u(k-1) learns from its snapshot (§S9.3): e_u = sgn(plant) e_c
    if (k >= 1) {
      const double e_c = r_n - y_n;
      Snapshot<1>& fs = ff_snap[c_prev];
      Snapshot<N>& bs = fb_snap[c_prev];
      ff[c_prev].learn(+e_c, fs.Z, fs.Y, fs.X_prev, fs.U_prev, s.eta, s.alpha, s.J_max);
      fb[c_prev].learn(-e_c, bs.Z, bs.Y, bs.X_prev, bs.U_prev, s.eta, s.alpha, s.J_max);
    }
    // 4. the controllers' outputs, and their snapshots: eq. (13), U = sum_i w_i (-N_FB,i + N_FF,i),
    //    evaluates both pairs (as the diagram does); active_pair_only skips the one whose crisp
    //    weight is 0, which gives the same numbers
    const std::array<double, 2> w_c{c == 0 ? 1.0 : 0.0, c == 0 ? 0.0 : 1.0};
    for (int i = 0; i < 2; ++i) {
      if (s.active_pair_only && i != c) continue;
      fb_snap[i].Y = fb[i].forward(fb[i].X, fb_snap[i].Z);
      fb_snap[i].X_prev = fb[i].X_prev;
      fb_snap[i].U_prev = fb[i].U_prev;
      ff_snap[i].Y = ff[i].forward(ff[i].X, ff_snap[i].Z);
      ff_snap[i].X_prev = ff[i].X_prev;
      ff_snap[i].U_prev = ff[i].U_prev;
    }
    double u_mix, nfb, nff;
    if (s.active_pair_only) {
      nfb = fb_snap[c].Y;
      nff = ff_snap[c].Y;
      u_mix = -nfb + nff;
    } else {
      nfb = w_c[0] * fb_snap[0].Y + w_c[1] * fb_snap[1].Y;
      nff = w_c[0] * ff_snap[0].Y + w_c[1] * ff_snap[1].Y;
      u_mix = w_c[0] * (-fb_snap[0].Y + ff_snap[0].Y) + w_c[1] * (-fb_snap[1].Y + ff_snap[1].Y);
    }
    // 5. the control (§S9.1), limited (§S4)
    const double u = std::clamp(s.Ku * u_mix, -s.umax, s.umax);
    // the records of this step, and the MSE% sums (§S11)
    const double e = r - y;
    num_all += e * e;
    den_all += r * r;
    if (k < first_end) num_first += e * e, den_first += r * r;
    if (k >= last_begin) num_last += e * e, den_last += r * r;
    rows[k] = {t, r, y, u, y_n, yhat[a], yhat[0], yhat[1], nfb, nff, u_mix,
               den_all > 0.0 ? 100.0 * num_all / den_all : 0.0};
    // 6. every network advances (§S9.2 step 6)
    const Vec1 u_n(u / s.Ku), r_in(r_n);
    for (int m = 0; m < 2; ++m) {
      id[m].advance(u_n);
      fb[m].advance(X_hat[m]);
      ff[m].advance(r_in);
    }
    c_prev = c;
    // 7. the plant over [t_k, t_k+1) with u held (§S1, §S3)
    plant.advance(u, h, s.nsub);
  }
  DirectMetrics out;
  out.mse_total = den_all > 0.0 ? 100.0 * num_all / den_all : 0.0;
  out.mse_first70 = den_first > 0.0 ? 100.0 * num_first / den_first : 0.0;
  out.mse_last70 = den_last > 0.0 ? 100.0 * num_last / den_last : 0.0;
  return out;
}

}  // namespace blockflow::bench
