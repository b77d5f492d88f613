#pragma once
// The RTNN kernels (kernels/rtnn_kernel.h: the arithmetic over the network's sizes, and the
// identifier's and controllers' steps) as the blocks run them: through a BlockContext, in a copy
// compiled for the network's size when there is one.
#include <string>
#include <type_traits>
#include <utility>

#include "blockflow/block.h"
#include "kernels/rtnn_kernel.h"
#include "neural/rtnn.h"

namespace blockflow::blocks::rtnn {

// Compiled mode (docs/compiled.md): a network block's output or update as a call of its kernel
// in the generated code, `kernel` ("IdentifierKernel" or "ControllerKernel") at the block's sizes,
// with its Learning written as `learning` (a braced initializer of `learning_type`) and its first
// `inputs` and `outputs` ports.
void emit_kernel_call(CodeWriter& w, bool output, const char* kernel, const Shape& s, const char* learning_type,
                      const std::string& learning, int inputs, int outputs);

// A kernel's Io over a BlockContext: port p's first value, looked up when the kernel asks.
struct ContextIo {
  const BlockContext& ctx;
  const double* in(int p) const { return ctx.in(p).data(); }
  double* out(int p) const { return ctx.out(p).data(); }
};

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
