#include "blockflow/block.h"
#include "blockflow/codegen.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <new>
#include <unordered_set>

#include "blockflow/errors.h"

namespace blockflow {

// --- the block arena ---
// Blocks are made once, when a diagram is built, and freed with it; while time runs the step
// loops read each block's object (its vtable pointer and first members). From the general heap
// each block would lie between the allocations its constructor makes (its declarations, port
// names), one block per cache line or worse; here consecutive blocks share lines. A chunk is
// kChunkBytes long and aligned to its length, so the chunk of any object is its address with the
// low bits cleared; its header counts the objects not yet deleted. Small objects are carved one
// after the other from the current chunk; an object of more than kLargeObject bytes gets a
// chunk of its own. A chunk is freed when its last object is, unless it is the current one.
// Under AddressSanitizer blocks come from the general heap, so that it checks them.
namespace {
#if defined(__SANITIZE_ADDRESS__)  // GCC
constexpr bool kArena = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)  // clang (the fuzzer's build)
constexpr bool kArena = false;
#else
constexpr bool kArena = true;
#endif
#else
constexpr bool kArena = true;
#endif
constexpr std::size_t kChunkBytes = std::size_t{64} * 1024;
constexpr std::size_t kLargeObject = kChunkBytes / 4;
constexpr std::size_t kMaxAlign = 4096;
constexpr std::size_t kMinAlign = __STDCPP_DEFAULT_NEW_ALIGNMENT__;
constexpr std::size_t kHeaderBytes = 64;  // the first object starts a cache line

struct ChunkHeader {
  std::size_t live = 0;  // objects allocated in the chunk and not yet deleted
};

std::size_t round_up(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }

class BlockArena {
 public:
  void* allocate(std::size_t size, std::size_t align) {
    align = std::max(align, kMinAlign);
    if (align > kMaxAlign || size > std::numeric_limits<std::size_t>::max() / 2) throw std::bad_alloc();
    size = round_up(std::max<std::size_t>(size, 1), align);
    const std::lock_guard<std::mutex> lock(mutex_);
    if (size > kLargeObject) {  // a chunk of its own, the object at its first aligned place
      const std::size_t at = round_up(kHeaderBytes, align);
      char* chunk = new_chunk(round_up(at + size, kChunkBytes));
      header(chunk)->live = 1;
      return chunk + at;
    }
    std::size_t at = round_up(used_, align);
    if (current_ == nullptr || at + size > kChunkBytes) {
      char* chunk = new_chunk(kChunkBytes);
      retire_current();
      current_ = chunk;
      at = round_up(kHeaderBytes, align);
    }
    used_ = at + size;
    ++header(current_)->live;
    return current_ + at;
  }

  // A pointer the arena did not hand out (a block type with its own operator new but not its
  // own operator delete, whose memory then comes here) goes back to the general heap.
  void deallocate(void* p, std::size_t align) noexcept {
    if (p == nullptr) return;
    char* chunk = chunk_of(p);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (chunks_.count(chunk) != 0) {
        if (--header(chunk)->live == 0 && chunk != current_) free_chunk(chunk);
        return;
      }
    }
    if (align > kMinAlign) ::operator delete(p, std::align_val_t(align));
    else ::operator delete(p);
  }

 private:
  static ChunkHeader* header(char* chunk) { return reinterpret_cast<ChunkHeader*>(chunk); }
  static char* chunk_of(void* p) {
    return reinterpret_cast<char*>(reinterpret_cast<std::uintptr_t>(p) & ~std::uintptr_t{kChunkBytes - 1});
  }
  char* new_chunk(std::size_t bytes) {
    void* chunk = std::aligned_alloc(kChunkBytes, bytes);
    if (chunk == nullptr) throw std::bad_alloc();
    try {
      chunks_.insert(static_cast<char*>(chunk));
    } catch (...) {
      std::free(chunk);
      throw;
    }
    new (chunk) ChunkHeader();
    return static_cast<char*>(chunk);
  }
  void free_chunk(char* chunk) {
    chunks_.erase(chunk);
    std::free(chunk);
  }
  void retire_current() {
    if (current_ != nullptr && header(current_)->live == 0) free_chunk(current_);
    current_ = nullptr;
  }

  std::mutex mutex_;
  std::unordered_set<char*> chunks_;  // every chunk allocated and not freed
  char* current_ = nullptr;  // the chunk small objects come from
  std::size_t used_ = 0;     // bytes of it in use, header included
};

// Never destroyed: a block may be deleted by a static destructor after this file's statics.
BlockArena& arena() {
  static BlockArena* const a = new BlockArena();
  return *a;
}
}  // namespace

void* Block::operator new(std::size_t size) {
  if constexpr (!kArena) return ::operator new(size);
  return arena().allocate(size, kMinAlign);
}

void* Block::operator new(std::size_t size, std::align_val_t align) {
  if constexpr (!kArena) return ::operator new(size, align);
  return arena().allocate(size, static_cast<std::size_t>(align));
}

void* Block::operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return operator new(size);
  } catch (...) {
    return nullptr;
  }
}

void* Block::operator new(std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  try {
    return operator new(size, align);
  } catch (...) {
    return nullptr;
  }
}

void Block::operator delete(void* p) noexcept {
  if constexpr (!kArena) return ::operator delete(p);
  arena().deallocate(p, kMinAlign);
}

void Block::operator delete(void* p, std::align_val_t align) noexcept {
  if constexpr (!kArena) return ::operator delete(p, align);
  arena().deallocate(p, static_cast<std::size_t>(align));
}

void Block::initialize(Vector x0, Vector xd0) const {
  x0.setZero();
  xd0.setZero();
}

void Block::derivatives(const BlockContext&, Vector xdot) const { xdot.setZero(); }

void Block::update(const BlockContext&, Vector) const {}

void Block::report_metrics(const BlockContext&, std::vector<Metric>&) const {}
bool Block::emit_code(CodePhase, CodeWriter&) const { return false; }

void Block::initial_outputs(const BlockContext&) const {}

double Block::next_time_event(double) const { return std::numeric_limits<double>::infinity(); }

bool is_identifier(std::string_view s) {
  const auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; };
  return !s.empty() && s.size() <= 128 && alpha(s[0]) &&
         std::all_of(s.begin(), s.end(), [&](char c) { return alpha(c) || (c >= '0' && c <= '9'); });
}

namespace {
// Port names are written in connections as "block.port": identifiers.
void check_port_name(const std::string& name, const char* kind) {
  if (!is_identifier(name))
    throw BlockError(std::string("the block type declares ") + kind + " \"" + name +
                         "\", which is not an identifier (letters, digits and '_'): connections could not name it",
                     "block.failed");
}
}  // namespace

int Block::add_input(std::string name, int width) {
  check_port_name(name, "input");
  if (num_inputs() >= kMaxPortsPerBlock)
    throw BlockError("a block may have at most " + std::to_string(kMaxPortsPerBlock) + " inputs", "block.too_many_ports");
  d_->inputs.push_back({std::move(name), width});
  return num_inputs() - 1;
}

int Block::add_output(std::string name, int width) {
  check_port_name(name, "output");
  if (num_outputs() >= kMaxPortsPerBlock)
    throw BlockError("a block may have at most " + std::to_string(kMaxPortsPerBlock) + " outputs", "block.too_many_ports");
  d_->outputs.push_back({std::move(name), width});
  return num_outputs() - 1;
}

void Block::set_direct_feedthrough(int input, int output, bool feeds) {
  auto key = std::make_pair(input, output);
  auto it = std::find(d_->no_feedthrough_pairs.begin(), d_->no_feedthrough_pairs.end(), key);
  if (!feeds && it == d_->no_feedthrough_pairs.end()) d_->no_feedthrough_pairs.push_back(key);
  if (feeds && it != d_->no_feedthrough_pairs.end()) d_->no_feedthrough_pairs.erase(it);
}

bool Block::has_direct_feedthrough(int input, int output) const {
  if (d_->no_feedthrough) return false;
  return std::find(d_->no_feedthrough_pairs.begin(), d_->no_feedthrough_pairs.end(), std::make_pair(input, output)) ==
         d_->no_feedthrough_pairs.end();
}

int Block::input_index(std::string_view name) const {
  for (int i = 0; i < num_inputs(); ++i)
    if (d_->inputs[i].name == name) return i;
  return -1;
}

int Block::output_index(std::string_view name) const {
  for (int i = 0; i < num_outputs(); ++i)
    if (d_->outputs[i].name == name) return i;
  return -1;
}

int Block::common_input_width(std::span<const int> widths, bool allow_scalar_expansion) const {
  int w = kInheritWidth;
  for (int x : widths) {
    if (x == kInheritWidth) continue;
    if (w == kInheritWidth || (allow_scalar_expansion && w == 1)) {
      w = x;
    } else if (x != w && !(allow_scalar_expansion && x == 1)) {
      std::string list;
      for (std::size_t i = 0; i < widths.size(); ++i) {
        if (widths[i] == kInheritWidth) continue;
        if (!list.empty()) list += ", ";
        list += d_->inputs[i].name + " width " + std::to_string(widths[i]);
      }
      throw BlockError("inputs must have equal widths" + std::string(allow_scalar_expansion ? " (or width 1)" : "") +
                           ", got " + list,
                       "connect.width");
    }
  }
  return w;
}

void Block::resolve_widths(std::span<const int> input_widths) {
  // Outputs of declared widths: nothing to infer, and the inputs need not agree with each other.
  bool inherits = false;
  for (const Port& p : d_->outputs) inherits = inherits || p.width == kInheritWidth;
  if (inherits) resolve_elementwise_widths(input_widths, false);
}

void Block::resolve_elementwise_widths(std::span<const int> input_widths, bool scalar_expansion) {
  const int w = common_input_width(input_widths, scalar_expansion);
  if (w == kInheritWidth) return;
  for (int i = 0; i < num_outputs(); ++i)
    if (d_->outputs[i].width == kInheritWidth) d_->outputs[i].width = w;
}

}  // namespace blockflow
