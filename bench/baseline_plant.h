#pragma once
// The paper's plant written by hand, for the baselines: no engine, Eigen fixed-size types only.
//
//   DC motor (SPEC §S1, eqs. 15-16 corrected), x = [i_a, omega_m, theta_m]:
//     La di_a/dt      = e_a - Ra i_a - Kb omega_m
//     Jm domega_m/dt  = Ki i_a - Bm omega_m            (J_L = T_L = 0: the nominal, linear motor)
//     dtheta_m/dt     = omega_m
//   integrated over each control period Tm with e_a held, by nsub classical RK4 steps of Tm/nsub;
//   after every RK4 step the backlash (SPEC §S2, the play operator) moves the load angle:
//     up = m (theta_m - CR), dn = m (theta_m - CL)
//     theta_L = up if up > theta_L;  dn if dn < theta_L;  unchanged otherwise
//
// Everything is inline so that each baseline compiles into one straight loop, the way one would
// write it by hand.
#include <Eigen/Dense>
#include <cmath>

namespace blockflow::bench {

// The sample time t_k = k Tm as written in decimals: the double nearest k Tm, which is what the
// engine's tick times are for a decimal period (for Tm = 0.01, k / 100: 35 / 100 = 0.35, where
// 35 * 0.01 = 0.35000000000000003). Tm must be 1 / n s for a whole n, as it is here.
inline double sample_time(long long k, double Tm) { return static_cast<double>(k) / std::round(1.0 / Tm); }

struct MotorParams {
  double La = 0.055, Ra = 7.56, Kb = 3.475, Ki = 3.475, Jm = 0.068, Bm = 0.03475;  // SPEC §S1, Table 1
};

struct BacklashParams {
  double m = 1.0, CR = 0.2, CL = -0.2, initial = 0.0;  // SPEC §S2
};

class Plant {
 public:
  Plant(const MotorParams& motor, const BacklashParams& gear) : p_(motor), g_(gear), theta_L_(gear.initial) {
    backlash();  // the load angle at t = 0 follows the motor's from the start
  }

  double theta_motor() const { return x_[2]; }
  double theta_load() const { return theta_L_; }

  // Holds e_a over one control period of `nsub` RK4 steps of length h, the backlash after each.
  void advance(double e_a, double h, int nsub) {
    for (int i = 0; i < nsub; ++i) {
      const Eigen::Vector3d k1 = f(x_, e_a);
      const Eigen::Vector3d k2 = f(x_ + (0.5 * h) * k1, e_a);
      const Eigen::Vector3d k3 = f(x_ + (0.5 * h) * k2, e_a);
      const Eigen::Vector3d k4 = f(x_ + h * k3, e_a);
      x_ += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      backlash();
    }
  }

 private:
  Eigen::Vector3d f(const Eigen::Vector3d& x, double e_a) const {
    return {(e_a - p_.Ra * x[0] - p_.Kb * x[1]) / p_.La,  // eq. (15)
            (p_.Ki * x[0] - p_.Bm * x[1]) / p_.Jm,        // eq. (16)
            x[1]};
  }
  void backlash() {
    const double up = g_.m * (x_[2] - g_.CR), dn = g_.m * (x_[2] - g_.CL);
    if (up > theta_L_) theta_L_ = up;       // eq. (17), engaged moving up
    else if (dn < theta_L_) theta_L_ = dn;  // eq. (18), engaged moving down
  }

  MotorParams p_;
  BacklashParams g_;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  double theta_L_;
};

// The same plant with the state in three doubles and every expression written out, as one might
// write it without Eigen: the same operations in the same order as Plant. GCC 12 compiles
// Plant's Vector3d expressions with stores and reloads through the stack in the open loop; this
// one stays in registers (docs/performance.md, "the open loop written with scalars").
class ScalarPlant {
 public:
  ScalarPlant(const MotorParams& motor, const BacklashParams& gear) : p_(motor), g_(gear), theta_L_(gear.initial) {
    backlash();
  }

  double theta_motor() const { return th_; }
  double theta_load() const { return theta_L_; }

  void advance(double e_a, double h, int nsub) {
    const double half = 0.5 * h, sixth = h / 6.0;
    for (int i = 0; i < nsub; ++i) {
      double a1, w1, t1, a2, w2, t2, a3, w3, t3, a4, w4, t4;
      f(ia_, om_, e_a, a1, w1, t1);
      f(ia_ + half * a1, om_ + half * w1, e_a, a2, w2, t2);
      f(ia_ + half * a2, om_ + half * w2, e_a, a3, w3, t3);
      f(ia_ + h * a3, om_ + h * w3, e_a, a4, w4, t4);
      ia_ += sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
      om_ += sixth * (w1 + 2.0 * w2 + 2.0 * w3 + w4);
      th_ += sixth * (t1 + 2.0 * t2 + 2.0 * t3 + t4);
      backlash();
    }
  }

 private:
  void f(double ia, double om, double e_a, double& dia, double& dom, double& dth) const {
    dia = (e_a - p_.Ra * ia - p_.Kb * om) / p_.La;  // eq. (15)
    dom = (p_.Ki * ia - p_.Bm * om) / p_.Jm;        // eq. (16)
    dth = om;
  }
  void backlash() {
    const double up = g_.m * (th_ - g_.CR), dn = g_.m * (th_ - g_.CL);
    if (up > theta_L_) theta_L_ = up;
    else if (dn < theta_L_) theta_L_ = dn;
  }

  MotorParams p_;
  BacklashParams g_;
  double ia_ = 0.0, om_ = 0.0, th_ = 0.0;
  double theta_L_;
};

}  // namespace blockflow::bench
