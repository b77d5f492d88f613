#include "neural/rtnn.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "blockflow/errors.h"

namespace blockflow::blocks::rtnn {

// The loops below are written out by hand over the flat arrays: the networks are a handful of
// numbers (N = 5 in the paper), where an Eigen dynamic-size expression costs more in set-up
// than in arithmetic (bench/: the direct scheme's networks took about 40 % fewer instructions
// written this way). Matrices are column-major: C(l, n) = C[l + L n],
// B(n, m) = B[n + N m].

void forward(const Net& net, const Eigen::Ref<const Eigen::VectorXd>& X, Scratch& s) {
  const Eigen::Index N = net.J.size(), L = net.C.rows();
  const double* x = X.data();
  const double* C = net.C.data();
  double* Z = s.Z.data();
  double* Y = s.Y.data();
  for (Eigen::Index n = 0; n < N; ++n) Z[n] = std::tanh(x[n]);
  for (Eigen::Index l = 0; l < L; ++l) {
    double acc = 0.0;
    for (Eigen::Index n = 0; n < N; ++n) acc += C[l + L * n] * Z[n];
    Y[l] = std::tanh(acc);
  }
}

void backprop_state(const Net& net, Scratch& s) {
  const Eigen::Index N = net.J.size(), L = net.C.rows();
  const double* C = net.C.data();
  const double* Z = s.Z.data();
  const double* Y = s.Y.data();
  const double* E = s.E.data();
  double* delta = s.delta.data();
  double* R = s.R.data();
  for (Eigen::Index l = 0; l < L; ++l) delta[l] = (1.0 - Y[l] * Y[l]) * E[l];
  for (Eigen::Index n = 0; n < N; ++n) {
    double acc = 0.0;
    for (Eigen::Index l = 0; l < L; ++l) acc += C[l + L * n] * delta[l];
    R[n] = acc * (1.0 - Z[n] * Z[n]);
  }
}

void backprop(const Net& net, const Eigen::Ref<const Eigen::VectorXd>& X_prev,
              const Eigen::Ref<const Eigen::VectorXd>& U_prev, Scratch& s, double scale) {
  backprop_state(net, s);
  const Eigen::Index N = net.J.size(), M = net.B.cols(), L = net.C.rows();
  const double* Xp = X_prev.data();
  const double* Up = U_prev.data();
  const double* Z = s.Z.data();
  const double* delta = s.delta.data();
  const double* R = s.R.data();
  double* nJ = s.nJ.data();
  double* nB = s.nB.data();
  double* nC = s.nC.data();
  for (Eigen::Index n = 0; n < N; ++n)
    for (Eigen::Index l = 0; l < L; ++l) nC[l + L * n] = delta[l] * Z[n];
  for (Eigen::Index n = 0; n < N; ++n) nJ[n] = R[n] * Xp[n];
  for (Eigen::Index m = 0; m < M; ++m)
    for (Eigen::Index n = 0; n < N; ++n) nB[n + N * m] = R[n] * Up[m];
  if (scale != 1.0) {
    for (Eigen::Index i = 0; i < L * N; ++i) nC[i] *= scale;
    for (Eigen::Index i = 0; i < N; ++i) nJ[i] *= scale;
    for (Eigen::Index i = 0; i < N * M; ++i) nB[i] *= scale;
  }
}

void apply(Net& net, const Scratch& s, double eta, double alpha, double J_max) {
  // J, B, C lie one after the other in the net and in the scratch's correction (nJ, nB, nC),
  // and so do their momentum memories dJ, dB, dC: one loop over all the weights.
  const Eigen::Index N = net.J.size(), count = N + net.B.size() + net.C.size();
  double* W = net.J.data();
  double* dW = net.dJ.data();
  const double* nW = s.nJ.data();
  for (Eigen::Index i = 0; i < count; ++i) {
    W[i] += eta * nW[i] + alpha * dW[i];
    dW[i] = nW[i];
  }
  for (Eigen::Index n = 0; n < N; ++n) W[n] = std::min(std::max(W[n], -J_max), J_max);
}

void advance(const Net& net, Vec& X, Vec& X_prev, const Eigen::Ref<const Eigen::VectorXd>& U, Vec& U_prev) {
  const Eigen::Index N = net.J.size(), M = net.B.cols();
  const double* J = net.J.data();
  const double* B = net.B.data();
  const double* u = U.data();
  double* x = X.data();
  double* xp = X_prev.data();
  double* up = U_prev.data();
  for (Eigen::Index m = 0; m < M; ++m) up[m] = u[m];
  for (Eigen::Index n = 0; n < N; ++n) {
    xp[n] = x[n];
    double acc = 0.0;
    for (Eigen::Index m = 0; m < M; ++m) acc += B[n + N * m] * up[m];
    x[n] = J[n] * xp[n] + acc;
  }
}

namespace {
std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}
}  // namespace

WeightGenerator::WeightGenerator(std::uint64_t seed, const std::string& stream) : s_(seed ^ fnv1a64(stream)) {}

double WeightGenerator::uniform(double lo, double hi) {
  s_ += 0x9e3779b97f4a7c15ull;
  std::uint64_t z = s_;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  const double u = static_cast<double>(z >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

void draw(Net& net, const Shape& shape, WeightGenerator& gen, const Ranges& r) {
  for (int n = 0; n < shape.N; ++n) net.J(n) = gen.uniform(r.J_lo, r.J_hi);
  for (int n = 0; n < shape.N; ++n)
    for (int m = 0; m < shape.M; ++m) net.B(n, m) = gen.uniform(r.B_lo, r.B_hi);
  for (int l = 0; l < shape.L; ++l)
    for (int n = 0; n < shape.N; ++n) net.C(l, n) = gen.uniform(r.C_lo, r.C_hi);
  net.dJ.setZero();
  net.dB.setZero();
  net.dC.setZero();
}

namespace {

std::string size_text(const Shape& s) {
  return "(M, N, L) = (" + std::to_string(s.M) + ", " + std::to_string(s.N) + ", " + std::to_string(s.L) + ")";
}

// A nested list of `rows` rows of `cols` numbers (a flat list of numbers when cols == 1 and
// flat_ok) into m.
void read_matrix(const nlohmann::json& v, int rows, int cols, Mat m, const std::string& where, const std::string& param,
                 const std::string& want) {
  auto fail = [&](const std::string& what) {
    throw ParamError(param, where + ": expected " + want + ", " + what);
  };
  if (!v.is_array() || static_cast<int>(v.size()) != rows)
    fail("got " + std::string(v.is_array() ? std::to_string(v.size()) + " rows" : v.type_name()));
  for (int r = 0; r < rows; ++r) {
    const auto& row = v[r];
    if (!row.is_array() || static_cast<int>(row.size()) != cols)
      fail("row " + std::to_string(r) + " is " +
           (row.is_array() ? std::to_string(row.size()) + " numbers long" : std::string(row.type_name())));
    for (int c = 0; c < cols; ++c) {
      if (!row[c].is_number()) fail("row " + std::to_string(r) + " element " + std::to_string(c) + " is not a number");
      const double x = row[c].get<double>();
      if (!std::isfinite(x)) fail("row " + std::to_string(r) + " element " + std::to_string(c) + " is not finite");
      m(r, c) = x;
    }
  }
}

}  // namespace

void load(Net& net, const Shape& shape, const std::string& reference, const std::filesystem::path& base_dir,
          const std::string& param) {
  const auto hash = reference.find('#');
  const std::string file = reference.substr(0, hash);
  const std::string pointer = hash == std::string::npos ? "" : reference.substr(hash + 1);
  if (file.empty()) throw ParamError(param, "expected \"file.json#/json/pointer\", got \"" + reference + "\"");
  std::filesystem::path path(file);
  if (path.is_relative() && !base_dir.empty()) path = base_dir / path;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParamError(param, "cannot read the weights file " + path.string());
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw ParamError(param, "the weights file " + path.string() + " is not valid JSON: " + e.what());
  }
  const nlohmann::json* obj = &doc;
  try {
    if (!pointer.empty()) obj = &doc.at(nlohmann::json::json_pointer(pointer));
  } catch (const std::exception&) {
    throw ParamError(param, "the weights file " + path.string() + " has nothing at the JSON pointer \"" + pointer + "\"");
  }
  const std::string where = path.string() + "#" + pointer;
  if (!obj->is_object() || !obj->contains("J") || !obj->contains("B") || !obj->contains("C"))
    throw ParamError(param, where + ": expected an object with J, B and C");
  for (const auto& [key, value] : obj->items())
    if (key != "J" && key != "B" && key != "C")
      throw ParamError(param, where + ": unexpected key \"" + key + "\" (expected J, B and C)");
  const auto& J = (*obj)["J"];
  const std::string want_J = "J: a list of N = " + std::to_string(shape.N) + " numbers for " + size_text(shape);
  if (!J.is_array() || static_cast<int>(J.size()) != shape.N)
    throw ParamError(param, where + ": expected " + want_J);
  for (int n = 0; n < shape.N; ++n) {
    if (!J[n].is_number() || !std::isfinite(J[n].get<double>()))
      throw ParamError(param, where + ": J element " + std::to_string(n) + " is not a finite number");
    net.J(n) = J[n].get<double>();
  }
  read_matrix((*obj)["B"], shape.N, shape.M, net.B, where + "/B", param,
              "N = " + std::to_string(shape.N) + " rows of M = " + std::to_string(shape.M) + " numbers for " +
                  size_text(shape));
  read_matrix((*obj)["C"], shape.L, shape.N, net.C, where + "/C", param,
              "L = " + std::to_string(shape.L) + " rows of N = " + std::to_string(shape.N) + " numbers for " +
                  size_text(shape));
  net.dJ.setZero();
  net.dB.setZero();
  net.dC.setZero();
}

}  // namespace blockflow::blocks::rtnn
