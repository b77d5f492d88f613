#include "neural/rtnn.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "blockflow/errors.h"
#include "neural/rtnn_kernels.h"

#include "blockflow/codegen.h"
#include "kernel_texts.h"

namespace blockflow::blocks::rtnn {

// The arithmetic is in rtnn_kernels.h, as templates over the sizes; these entry points run its
// generic copy (sizes read from the maps), which is what the blocks run for a shape they carry
// no specialised copy of, and what tests/unit/rtnn_test.cpp checks against finite differences.

namespace {
GenericDims dims_of(const Net& net) {
  return GenericDims(Shape{static_cast<int>(net.B.cols()), static_cast<int>(net.J.size()), static_cast<int>(net.C.rows())});
}
}  // namespace

namespace {
PassScratch<GenericDims> pass_of(const Shape& s) { return {GenericDims(s), 0}; }
}  // namespace

Scratch::Scratch(double* p, const Shape& s)
    : Z(p + pass_of(s).Z(), s.N),
      Y(p + pass_of(s).Y(), s.L),
      E(p + pass_of(s).E(), s.L),
      delta(p + pass_of(s).delta(), s.L),
      R(p + pass_of(s).R(), s.N),
      nJ(p + pass_of(s).nW(), s.N),
      nB(p + pass_of(s).nW() + s.N, s.N, s.M),
      nC(p + pass_of(s).nW() + s.N + s.N * s.M, s.L, s.N) {}

int Scratch::size(const Shape& s) { return pass_of(s).end(); }

void forward(const Net& net, const Eigen::Ref<const Eigen::VectorXd>& X, Scratch& s) {
  forward_k(dims_of(net), net.J.data(), X.data(), s.Z.data(), s.Y.data());
}

void backprop_state(const Net& net, Scratch& s) {
  backprop_state_k(dims_of(net), net.J.data(), s.Z.data(), s.Y.data(), s.E.data(), s.delta.data(), s.R.data());
}

void backprop(const Net& net, const Eigen::Ref<const Eigen::VectorXd>& X_prev,
              const Eigen::Ref<const Eigen::VectorXd>& U_prev, Scratch& s, double scale) {
  backprop_state(net, s);
  // nJ, nB, nC lie one after the other in the scratch, as the weights do in a net.
  corrections_k(dims_of(net), s.Z.data(), s.delta.data(), s.R.data(), X_prev.data(), U_prev.data(), scale, s.nJ.data());
}

void apply(Net& net, const Scratch& s, double eta, double alpha, double J_max) {
  apply_k(dims_of(net), net.J.data(), net.J.data(), s.nJ.data(), eta, alpha, J_max);
}

void advance(const Net& net, Vec& X, Vec& X_prev, const Eigen::Ref<const Eigen::VectorXd>& U, Vec& U_prev) {
  advance_k(dims_of(net), net.J.data(), X.data(), X_prev.data(), U.data(), U_prev.data());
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
  // A regular file of a sane size only: a FIFO or a device would block or never end.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw ParamError(param, "cannot read the weights file " + path.string() +
                                (std::filesystem::exists(path, ec) ? ": it is not a regular file" : ": no such file"));
  constexpr std::uintmax_t kMaxWeightsBytes = 256u << 20;
  if (const auto size = std::filesystem::file_size(path, ec); !ec && size > kMaxWeightsBytes)
    throw ParamError(param, "the weights file " + path.string() + " is " + std::to_string(size >> 20) +
                                " MiB; at most " + std::to_string(kMaxWeightsBytes >> 20) + " MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParamError(param, "cannot read the weights file " + path.string());
  std::ostringstream whole;
  whole << in.rdbuf();
  const std::string text = whole.str();
  // The rules of a diagram file: text (the parser would stop at a NUL as at the end), and no key
  // twice in one object (JSON readers differ on which one wins).
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw ParamError(param, "the weights file " + path.string() + " is not valid JSON: a NUL byte (\\x00) at byte " +
                                std::to_string(nul + 1) + "; a weights file is text");
  std::vector<std::vector<std::string>> keys;  // the keys seen in each object being read
  std::string duplicate;
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& value) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) keys.emplace_back();
    if (event == E::object_end && !keys.empty()) keys.pop_back();
    if (event == E::key && !keys.empty()) {
      const std::string k = value.get<std::string>();
      if (std::find(keys.back().begin(), keys.back().end(), k) != keys.back().end() && duplicate.empty()) duplicate = k;
      keys.back().push_back(k);
    }
    return true;
  };
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text, check);
  } catch (const std::exception& e) {
    // nlohmann's what() starts with its own "[json.exception.parse_error.101] ", which says
    // nothing to the user; the rest ("parse error at line 1, column 1: ...") does.
    std::string what = e.what();
    if (const auto at = what.find("] "); what.rfind("[json.exception.", 0) == 0 && at != std::string::npos)
      what = what.substr(at + 2);
    if (what.rfind("number overflow", 0) == 0) what += " (the largest number is about 1.8e308)";
    throw ParamError(param, "the weights file " + path.string() + " is not valid JSON: " + what);
  }
  if (!duplicate.empty())
    throw ParamError(param, "the weights file " + path.string() + " has the key \"" + duplicate +
                                "\" twice in one object; only one may be given");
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


void emit_kernel_call(CodeWriter& w, bool output, const char* kernel, const Shape& s, const char* learning_type,
                      const std::string& learning, int inputs, int outputs) {
  w.prelude("kernels/rtnn_kernel.h", kernel_text::rtnn_kernel);
  const std::string ns = "blockflow::blocks::rtnn::";
  const std::string dims = ns + "Dims<" + std::to_string(s.N) + ", " + std::to_string(s.M) + ", " + std::to_string(s.L) + ">";
  std::string io = ns + "PtrIo{{";
  for (int i = 0; i < 3; ++i) io += (i ? ", " : "") + (i < inputs ? "&" + w.in(i) : std::string("nullptr"));
  io += "}, {";
  for (int o = 0; o < 5; ++o) io += (o ? ", " : "") + (o < outputs ? "&" + w.out(o) : std::string("nullptr"));
  io += "}}";
  w.line("{");
  w.line("  static constexpr " + ns + learning_type + " p = " + learning + ";");
  w.line("  const " + ns + "PtrIo io = " + io + ";");
  if (output)
    w.line("  " + ns + kernel + "<" + dims + ">::output(p, &" + w.xd(0) + ", &" + w.work(0) + ", io);");
  else
    w.line("  " + ns + kernel + "<" + dims + ">::update(p, &" + w.work(0) + ", &" + w.xd(0) + ", io);");
  w.line("}");
}

}  // namespace blockflow::blocks::rtnn
