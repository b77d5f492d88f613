#include "blockflow/diagram_builder.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <string_view>
#include <unordered_map>

#include "suggest.h"

namespace blockflow {

namespace {
// A period or offset further from 1 s than 20 decades (below 1e-20 s, above 1e20 s) belongs to
// no physical system: next to ordinary ones, it is the one a sample-time error points at.
constexpr double kAbsurdDecades = 20.0;
}  // namespace

namespace {

constexpr long long kMaxTotal = 100'000'000;         // all signals, all states
constexpr long long kMaxBaseTicksPerPeriod = 10'000; // base = smallest period / q, q <= this
constexpr double kMaxTicks = 9007199254740992.0;  // 2^53: tick counts and k * base stay exact
constexpr double kTickTolerance = 1e-12;        // relative: a period or offset is n base ticks

std::string port_list(const std::vector<Port>& ports) {
  if (ports.empty()) return "(none)";
  std::string s;
  for (const auto& p : ports) s += (s.empty() ? "" : ", ") + p.name;
  return s;
}

std::vector<std::string> port_names(const std::vector<Port>& ports) {
  std::vector<std::string> names;
  for (const auto& p : ports) names.push_back(p.name);
  return names;
}

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

std::string width_text(int w) { return w == kInheritWidth ? "unresolved" : std::to_string(w); }

// A time as a short decimal, n / 10^digits with digits <= 15: the fewest digits whose decimal,
// rounded to the nearest double, is t itself (0.15 -> 15 / 100). False when there is none (a
// third, 1e-20) or n would pass 2^53.
bool as_decimal(double t, long long& n, int& digits) {
  double scale = 1.0;  // 10^digits, exact in a double up to 10^22
  for (digits = 0; digits <= 15; ++digits, scale *= 10.0) {
    const double v = std::round(t * scale);
    if (!(v <= kMaxTicks)) return false;
    if (v / scale == t) {
      n = static_cast<long long>(v);
      return true;
    }
  }
  return false;
}

long long pow10(int digits) {
  long long p = 1;
  for (int i = 0; i < digits; ++i) p *= 10;
  return p;
}

// The exact base tick num / den of times that are all short decimals: den = 10^(most digits)
// and num the greatest common divisor of the times in units of 1/den (g), reduced. den = 0
// when a time is not such a decimal, a numerator would pass 2^53, or the smallest time would be
// more than max_ticks ticks (then the base is searched for in floating point).
struct DecimalTick {
  long long num = 0, den = 0;
  int digits = 0;   // of the unit 10^-digits
  long long g = 0;  // the base in that unit
  // A period or offset (one of the times) in ticks, exactly.
  long long ticks(double t) const {
    long long n = 0;
    int d = 0;
    if (t == 0.0 || !as_decimal(t, n, d)) return 0;
    return n * pow10(digits - d) / g;
  }
};
DecimalTick decimal_tick(const std::vector<double>& times, long long max_ticks) {
  std::vector<long long> n(times.size());
  std::vector<int> digits(times.size());
  int most = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!as_decimal(times[i], n[i], digits[i])) return {};
    most = std::max(most, digits[i]);
  }
  long long g = 0, smallest = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const long long scale = pow10(most - digits[i]);
    if (n[i] > static_cast<long long>(kMaxTicks) / scale) return {};
    const long long scaled = n[i] * scale;
    g = std::gcd(g, scaled);
    smallest = i == 0 ? scaled : std::min(smallest, scaled);
  }
  if (g == 0 || smallest / g > max_ticks) return {};
  const long long den = pow10(most), r = std::gcd(g, den);
  return {g / r, den / r, most, g};
}

}  // namespace

void DiagramBuilder::add_block(std::string id, std::unique_ptr<Block> block, std::string pointer) {
  if (block && block->id().empty()) block->set_identity(id, block->type().empty() ? "cpp" : block->type());
  // A block made by Registry::create carries its BlockConfig's id, which the Diagram, its
  // messages and its recorders use; connections use this one. Two names for one block would
  // split them (find_block finding neither, two scopes both recorded as the config's id).
  if (block && block->id() != id)
    diags_.add("builder.id_mismatch", pointer,
               "block '" + block->id() + "' (" + block->type() + ") was added as '" + id +
                   "'; add it under the id it was made with (its BlockConfig's id)");
  entries_.push_back({std::move(id), std::move(block), std::move(pointer)});
}

void DiagramBuilder::connect(const std::string& from, const std::string& to, std::string pointer) {
  auto split = [](const std::string& s) {
    auto dot = s.find('.');
    return PortRef{s.substr(0, dot), dot == std::string::npos ? "" : s.substr(dot + 1)};
  };
  connect(split(from), split(to), std::move(pointer));
}

void DiagramBuilder::connect(PortRef from, PortRef to, std::string pointer) {
  edges_.push_back({std::move(from), std::move(to), std::move(pointer)});
}

std::unique_ptr<Diagram> DiagramBuilder::build() {
  if (built_) throw DiagramError("builder.reused", "", "a DiagramBuilder builds one diagram only");
  built_ = true;
  Diagnostics& diags = diags_;
  auto d = std::unique_ptr<Diagram>(new Diagram());
  d->keep_alive_ = std::move(keep_alive_);
  d->name_ = name_;
  d->line_of_ = line_of_;

  // ---- blocks and ids ----
  std::map<std::string, int> index;
  for (auto& e : entries_) {
    if (!e.block) continue;
    if (index.count(e.id)) {
      diags.add("block.duplicate_id", e.pointer, "block id '" + e.id + "' is used twice");
      continue;
    }
    index[e.id] = static_cast<int>(d->blocks_.size());
    d->blocks_.push_back(std::move(e.block));
  }
  std::vector<std::string> pointers(d->blocks_.size());
  for (auto& e : entries_)
    if (auto it = index.find(e.id); it != index.end() && pointers[it->second].empty()) pointers[it->second] = e.pointer;
  const int nb = static_cast<int>(d->blocks_.size());
  auto& blocks = d->blocks_;
  auto who = [&](int b) { return "block '" + blocks[b]->id() + "' (" + blocks[b]->type() + ")"; };
  auto block_ptr = [&](int b) { return pointers[b]; };
  d->block_pointers_ = pointers;
  // Two ports of one kind with one name could not be told apart in a connection. Such a
  // block's connections are then skipped (no second, confusing error about its ports).
  std::set<std::string> ambiguous_ports;
  for (int b = 0; b < nb; ++b) {
    for (const auto* ports : {&blocks[b]->inputs(), &blocks[b]->outputs()}) {
      std::vector<std::string_view> names;
      for (const auto& p : *ports) names.push_back(p.name);
      std::sort(names.begin(), names.end());
      const auto twice = std::adjacent_find(names.begin(), names.end());
      if (twice != names.end() && ambiguous_ports.insert(blocks[b]->id()).second)
        diags.add("block.failed", block_ptr(b),
                  who(b) + ": the block type declares two " + (ports == &blocks[b]->inputs() ? "inputs" : "outputs") +
                      " named '" + std::string(*twice) + "'; port names must be distinct");
    }
  }

  // ---- connections ----
  // Blocks with a skipped connection, here or in the loader (miswired_): no "unconnected" claims.
  std::set<std::string> partly_wired = miswired_;
  // source[b][i] = (block, port) driving input i of block b, or (-1, -1)
  std::vector<std::vector<std::pair<int, int>>> source(nb);
  std::vector<std::vector<std::string>> source_pointer(nb);
  for (int b = 0; b < nb; ++b) {
    source[b].assign(blocks[b]->num_inputs(), {-1, -1});
    source_pointer[b].assign(blocks[b]->num_inputs(), "");
  }
  auto resolve_block = [&](const PortRef& r, const std::string& ptr, const char* end) -> int {
    auto it = index.find(r.block);
    if (it != index.end()) return it->second;
    std::string near;
    for (const auto& [id, i] : index)
      if (id.size() > 1 && (id.find(r.block) != std::string::npos || r.block.find(id) != std::string::npos))
        near += (near.empty() ? "" : ", ") + id;
    if (near.empty()) {  // a misspelt id ("G" for g, "motr")
      std::vector<std::string> ids;
      for (const auto& [id, i] : index) ids.push_back(id);
      near = detail::closest_name(r.block, ids);
    }
    diags.add("connect.unknown_block", ptr + "/" + end,
              "no block '" + r.block + "' in the diagram (\"" + r.text() + "\")" + (near.empty() ? "" : "; similar: " + near));
    return -1;
  };
  const auto reported = [&](const std::string& id) { return ignored_.count(id) || ambiguous_ports.count(id); };
  for (const auto& e : edges_) {
    if (reported(e.from.block) || reported(e.to.block)) {  // already reported
      partly_wired.insert(e.to.block);
      // The other end is still checked: from a block with a bad parameter to a block that does
      // not exist is two mistakes, both listed.
      if (!reported(e.from.block)) resolve_block(e.from, e.pointer, "from");
      if (!reported(e.to.block)) resolve_block(e.to, e.pointer, "to");
      continue;
    }
    int fb = resolve_block(e.from, e.pointer, "from");
    int tb = resolve_block(e.to, e.pointer, "to");
    if (fb < 0 || tb < 0) {
      partly_wired.insert(e.to.block);  // its input is not also claimed unconnected
      continue;
    }
    int fp = -1, tp = -1;
    const Block& F = *blocks[fb];
    const Block& T = *blocks[tb];
    if (e.from.port.empty()) {
      if (F.num_outputs() == 1) fp = 0;
      else
        diags.add("connect.unknown_port", e.pointer + "/from",
                  who(fb) + " has " + std::to_string(F.num_outputs()) + " outputs; name one: \"" + e.from.block + ".<port>\" with port one of: " + port_list(F.outputs()));
    } else {
      fp = F.output_index(e.from.port);
      if (fp < 0) {
        std::string hint = F.input_index(e.from.port) >= 0 ? "; '" + e.from.port + "' is an input, connections go from an output" : "";
        if (hint.empty()) hint = detail::did_you_mean_aside(e.from.port, port_names(F.outputs()));
        diags.add("connect.unknown_port", e.pointer + "/from",
                  who(fb) + " has no output '" + e.from.port + "'" + hint + "; outputs: " + port_list(F.outputs()));
      }
    }
    if (e.to.port.empty()) {
      if (T.num_inputs() == 1) tp = 0;
      else
        diags.add("connect.unknown_port", e.pointer + "/to",
                  who(tb) + " has " + std::to_string(T.num_inputs()) + " inputs; name one: \"" + e.to.block + ".<port>\" with port one of: " + port_list(T.inputs()));
    } else {
      tp = T.input_index(e.to.port);
      if (tp < 0) {
        std::string hint = T.output_index(e.to.port) >= 0 ? "; '" + e.to.port + "' is an output, connections go to an input" : "";
        // u3 on a block with u1 and u2 is not a misspelt u1: the block has that many inputs
        // because its parameters say so (a sum's signs, a mux's inputs).
        if (hint.empty() && input_number(e.to.port) > 0 && T.num_inputs() > 0 && input_number(T.input(0).name) > 0)
          hint = "; it has " + std::to_string(T.num_inputs()) + " numbered input" + (T.num_inputs() == 1 ? "" : "s") +
                 ", as its parameters set";
        if (hint.empty()) hint = detail::did_you_mean_aside(e.to.port, port_names(T.inputs()));
        diags.add("connect.unknown_port", e.pointer + "/to",
                  who(tb) + " has no input '" + e.to.port + "'" + hint + "; inputs: " + port_list(T.inputs()));
      }
    }
    if (fp < 0 || tp < 0) {
      partly_wired.insert(e.to.block);  // do not also claim its inputs are unconnected
      continue;
    }
    if (source[tb][tp].first >= 0) {
      diags.add("connect.multiple_sources", e.pointer + "/to",
                "input " + T.id() + "." + T.input(tp).name + " already has a source (" + source_pointer[tb][tp] +
                    "); an input takes exactly one signal: add a sum or a mux to combine them");
      continue;
    }
    source[tb][tp] = {fb, fp};
    source_pointer[tb][tp] = e.pointer;
    d->connections_.push_back({fb, fp, tb, tp});
  }
  for (int b = 0; b < nb; ++b)
    for (int i = 0; i < blocks[b]->num_inputs(); ++i)
      if (source[b][i].first < 0 && !partly_wired.count(blocks[b]->id()))
        diags.add("connect.unconnected", block_ptr(b),
                  "input " + blocks[b]->id() + "." + blocks[b]->input(i).name + " of " + who(b) +
                      " is not connected; every input needs a source (use a constant block for a fixed value)");
  diags.throw_if_any();

  // ---- widths ----
  // Repeated passes: a block resolves once all its inputs are known; when a cycle of inherited
  // widths stops progress, blocks with some known inputs resolve early from those.
  {
    std::vector<char> final_done(nb, 0), failed(nb, 0), early(nb, 0);
    std::vector<std::vector<char>> early_outputs(nb);  // outputs given a width by an early call
    std::set<std::pair<int, int>> assumed_scalar;  // (block, input) taken as width 1
    auto input_widths = [&](int b) {
      std::vector<int> w(blocks[b]->num_inputs());
      for (int i = 0; i < blocks[b]->num_inputs(); ++i) {
        auto [sb, sp] = source[b][i];
        int declared = blocks[b]->input(i).width;
        w[i] = declared != kInheritWidth ? declared : blocks[sb]->output_port(sp).width;
      }
      return w;
    };
    auto outputs_known = [&](int b) {
      for (const auto& p : blocks[b]->outputs())
        if (p.width == kInheritWidth) return false;
      return true;
    };
    auto call_early = [&](int b, const std::vector<int>& w, auto&& call_fn) {
      std::vector<char> before;
      for (const auto& p : blocks[b]->outputs()) before.push_back(p.width == kInheritWidth);
      call_fn(b, w);
      early[b] = 1;
      early_outputs[b].resize(before.size(), 0);
      for (std::size_t o = 0; o < before.size(); ++o)
        if (before[o] && blocks[b]->output_port(static_cast<int>(o)).width != kInheritWidth) early_outputs[b][o] = 1;
    };
    auto call = [&](int b, const std::vector<int>& w) {
      try {
        blocks[b]->resolve_widths(w);
      } catch (const BlockError& e) {
        diags.add(e.id(), block_ptr(b), who(b) + ": " + e.what());
        failed[b] = 1;
      } catch (const ParamError& e) {
        diags.add(e.id(), block_ptr(b) + "/params/" + e.param(), who(b) + " parameter '" + e.param() + "': " + e.what());
        failed[b] = 1;
      } catch (const std::exception& e) {  // a bug in the block's code, not in the diagram
        diags.add("block.failed", block_ptr(b), who(b) + ": resolve_widths() threw: " + e.what());
        failed[b] = 1;
      } catch (...) {
        diags.add("block.failed", block_ptr(b), who(b) + ": resolve_widths() threw an exception that is not a std::exception");
        failed[b] = 1;
      }
    };
    // Worklist: a block is looked at again only when one of its sources gained widths, so a
    // diagram is resolved in time proportional to its connections, whatever its order.
    std::vector<std::vector<int>> consumers(nb);
    for (const auto& cn : d->connections_) consumers[cn.from_block].push_back(cn.to_block);
    std::vector<int> work;
    for (int b = nb - 1; b >= 0; --b) work.push_back(b);
    auto resolve_final = [&](int b) {
      auto w = input_widths(b);
      if (!std::all_of(w.begin(), w.end(), [](int x) { return x != kInheritWidth; })) return false;
      // Widths guessed early (to break a cycle) are recomputed from the full inputs; a
      // different answer means blocks downstream already used a wrong width.
      std::vector<int> guessed;
      for (int o = 0; o < blocks[b]->num_outputs(); ++o) {
        guessed.push_back(early[b] ? blocks[b]->output_port(o).width : kInheritWidth);
        if (early[b] && early_outputs[b][o]) blocks[b]->set_output_width(o, kInheritWidth);
      }
      call(b, w);
      for (int o = 0; o < blocks[b]->num_outputs(); ++o)
        if (early[b] && early_outputs[b][o] && blocks[b]->output_port(o).width != guessed[o]) {
          diags.add("width.unresolved", block_ptr(b),
                    "the width of " + blocks[b]->id() + "." + blocks[b]->output_port(o).name +
                        " in a loop of blocks that inherit widths was inferred as " + width_text(guessed[o]) +
                        " from part of its inputs, then as " + width_text(blocks[b]->output_port(o).width) +
                        " from all of them; give one block in the loop an explicit width");
          failed[b] = 1;
        }
      final_done[b] = 1;
      return true;
    };
    auto push_consumers = [&](int b) {
      for (int c : consumers[b])
        if (!final_done[c] && !failed[c]) work.push_back(c);
    };
    while (true) {
      while (!work.empty()) {
        const int b = work.back();
        work.pop_back();
        if (final_done[b] || failed[b]) continue;
        const bool had_outputs = outputs_known(b);
        if (resolve_final(b) || (!had_outputs && outputs_known(b))) push_consumers(b);
      }
      // Stuck: a cycle of inherited widths. Resolve early what partial inputs allow.
      bool progress = false;
      for (int b = 0; b < nb; ++b) {
        if (final_done[b] || failed[b] || outputs_known(b)) continue;
        auto w = input_widths(b);
        if (std::any_of(w.begin(), w.end(), [](int x) { return x != kInheritWidth; })) {
          call_early(b, w, call);
          if (outputs_known(b)) {
            progress = true;
            push_consumers(b);
          }
        }
      }
      if (progress) continue;
      // A loop in which every block inherits (integrator -> gain -> integrator): as Simulink
      // does, take the first such block's unknown inputs as scalars. The check below reports
      // it if the loop later turns out wider.
      for (int b = 0; b < nb && !progress; ++b) {
        if (final_done[b] || failed[b] || outputs_known(b)) continue;
        auto w = input_widths(b);
        for (int i = 0; i < static_cast<int>(w.size()); ++i)
          if (w[i] == kInheritWidth) {
            w[i] = 1;
            assumed_scalar.insert({b, i});
          }
        call_early(b, w, call);
        if (outputs_known(b)) {
          progress = true;
          push_consumers(b);
        }
      }
      if (!progress) break;
    }
    const bool any_failed = std::any_of(failed.begin(), failed.end(), [](char f) { return f != 0; });
    for (int b = 0; b < nb; ++b) {
      if (failed[b]) continue;
      std::string unresolved;
      for (const auto& p : blocks[b]->outputs())
        if (p.width == kInheritWidth) unresolved += (unresolved.empty() ? "" : ", ") + p.name;
      if (!final_done[b] || !unresolved.empty()) {
        if (any_failed) continue;  // downstream of a block already reported
        diags.add("width.unresolved", block_ptr(b),
                  "the width of " + who(b) + (unresolved.empty() ? " inputs" : " output(s) " + unresolved) +
                      " cannot be inferred (a loop of blocks that all inherit widths); give one block in the loop an explicit width, e.g. an integrator's or unit_delay's vector 'initial'");
        continue;
      }
      for (const auto& p : blocks[b]->outputs())
        if (p.width < 1 || p.width > kMaxPortWidth)
          diags.add("width.invalid", block_ptr(b),
                    who(b) + " output " + p.name + " has width " + std::to_string(p.width) + "; expected 1 to " + std::to_string(kMaxPortWidth));
    }
    // Every connection: source width equals the input's width. Checked also when a block failed
    // above, wherever both widths are known: a mismatch upstream is often what made a block
    // downstream fail (a 3-wide signal into a 2 x 2 gain, then the gain's 2 into a demux of 3).
    for (std::size_t c = 0; c < d->connections_.size(); ++c) {
      const auto& cn = d->connections_[c];
      const Block& F = *blocks[cn.from_block];
      Block& T = *blocks[cn.to_block];
      int fw = F.output_port(cn.from_port).width;
      int tw = T.input(cn.to_port).width;
      if (fw == kInheritWidth || fw < 1 || fw > kMaxPortWidth) continue;  // not known: reported above
      if (assumed_scalar.count({cn.to_block, cn.to_port}) && fw != 1) {
        diags.add("width.unresolved", source_pointer[cn.to_block][cn.to_port],
                  "the widths around " + who(cn.to_block) + " cannot be inferred: every block in its loop inherits its "
                  "width; it was taken as 1, but " + F.id() + "." + F.output_port(cn.from_port).name + " has width " +
                  std::to_string(fw) + ". Give one block in the loop an explicit width (a vector 'initial')");
      } else if (tw != kInheritWidth && tw != fw) {
        diags.add("connect.width", source_pointer[cn.to_block][cn.to_port],
                  F.id() + "." + F.output_port(cn.from_port).name + " (width " + width_text(fw) + ") -> " + T.id() + "." +
                      T.input(cn.to_port).name + " (width " + width_text(tw) + "): widths must match; " + who(cn.to_block) +
                      " expects width " + width_text(tw) + " at " + T.input(cn.to_port).name +
                      ", from its parameters or its type (`blockflow blocks " + T.type() + "` says which)");
      } else {
        T.set_input_width(cn.to_port, fw);
      }
    }
    diags.throw_if_any();
  }

  // ---- layout ----
  long long signal = 0, xs = 0, xds = 0, works = 0;
  d->layouts_.resize(nb);
  for (int b = 0; b < nb; ++b) {
    BlockLayout& L = d->layouts_[b];
    for (const auto& p : blocks[b]->outputs()) {
      L.output_offset.push_back(static_cast<int>(signal));
      L.output_width.push_back(p.width);
      signal += p.width;
      if (signal > kMaxTotal) break;
    }
    L.x_offset = static_cast<int>(xs);
    L.x_size = blocks[b]->continuous_state_size();
    L.xd_offset = static_cast<int>(xds);
    L.xd_size = blocks[b]->discrete_state_size();
    if (L.x_size < 0 || L.xd_size < 0 || L.x_size > kMaxTotal || L.xd_size > kMaxTotal)
      diags.add("state.invalid", block_ptr(b),
                who(b) + " declares a continuous state of " + std::to_string(L.x_size) + " and a discrete state of " +
                    std::to_string(L.xd_size) + " values; each must be in [0, " + std::to_string(kMaxTotal) + "]");
    xs += std::max(0, L.x_size);
    xds += std::max(0, L.xd_size);
    L.work_offset = static_cast<int>(works);
    L.work_size = blocks[b]->work_size();
    if (L.work_size < 0 || L.work_size > kMaxTotal)
      diags.add("state.invalid", block_ptr(b),
                who(b) + " declares a work area of " + std::to_string(L.work_size) + " values; it must be in [0, " +
                    std::to_string(kMaxTotal) + "]");
    works += std::max(0, L.work_size);
    if (signal > kMaxTotal || xs > kMaxTotal || xds > kMaxTotal || works > kMaxTotal) {
      diags.add("diagram.too_large", block_ptr(b), "the diagram's signals or states exceed " + std::to_string(kMaxTotal) + " values");
      break;
    }
  }
  diags.throw_if_any();
  d->signal_size_ = static_cast<int>(signal);
  d->x_size_ = static_cast<int>(xs);
  d->xd_size_ = static_cast<int>(xds);
  d->work_size_ = static_cast<int>(works);
  for (int b = 0; b < nb; ++b) {
    BlockLayout& L = d->layouts_[b];
    for (int i = 0; i < blocks[b]->num_inputs(); ++i) {
      auto [sb, sp] = source[b][i];
      L.input_offset.push_back(d->layouts_[sb].output_offset[sp]);
      L.input_width.push_back(blocks[sb]->output_port(sp).width);
    }
  }
  // The packed form of every layout, block after block in one array (BlockLayout::packed).
  {
    std::size_t total = 0;
    for (const BlockLayout& L : d->layouts_)
      total += BlockLayout::kPackedPorts + 2 * (L.input_offset.size() + L.output_offset.size());
    std::vector<int>& p = d->packed_layouts_;
    p.reserve(total);
    for (BlockLayout& L : d->layouts_) {
      const std::size_t start = p.size();
      p.insert(p.end(), {L.x_offset, L.x_size, L.xd_offset, L.xd_size, L.work_offset, L.work_size,
                         static_cast<int>(L.input_offset.size()), static_cast<int>(L.output_offset.size())});
      for (std::size_t i = 0; i < L.input_offset.size(); ++i) p.insert(p.end(), {L.input_offset[i], L.input_width[i]});
      for (std::size_t i = 0; i < L.output_offset.size(); ++i) p.insert(p.end(), {L.output_offset[i], L.output_width[i]});
      L.packed = p.data() + start;  // stable: reserved above
    }
  }

  // ---- sample times ----
  {
    for (int b = 0; b < nb; ++b) {
      const SampleTime& st = blocks[b]->sample_time();
      if (st.is_fixed_in_minor_step()) d->time_event_blocks_.push_back(b);
      if (st.is_discrete()) {
        if (!(std::isfinite(st.period) && st.period > 0))
          diags.add("sample_time.invalid", block_ptr(b), who(b) + " has sample period " + format_number(st.period) + "; expected > 0");
        else if (!(std::isfinite(st.offset) && st.offset >= 0 && st.offset < st.period))
          diags.add("sample_time.invalid", block_ptr(b), who(b) + " has offset " + format_number(st.offset) + "; expected 0 <= offset < period");
      }
      if (blocks[b]->continuous_state_size() > 0 && !st.is_continuous() && !st.is_inherited())
        diags.add("sample_time.invalid", block_ptr(b),
                  who(b) + " has continuous state but a " + st.describe() + " sample time; blocks with continuous state are continuous");
    }
    diags.throw_if_any();
    // Inheritance: all constant -> constant; any continuous -> continuous; several discrete rates
    // or fixed-in-minor-step drivers -> fixed in minor step; one discrete rate -> that rate.
    std::vector<char> done(nb, 0), declared(nb, 0);  // declared: its own sample time, not inherited
    for (int b = 0; b < nb; ++b) {
      declared[b] = !blocks[b]->sample_time().is_inherited();
      if (!blocks[b]->sample_time().is_inherited()) done[b] = 1;
      else if (blocks[b]->continuous_state_size() > 0) { blocks[b]->set_sample_time(SampleTime::continuous()); done[b] = 1; }
    }
    // Worklist over the connections, as for the widths.
    std::vector<std::vector<int>> fed(nb);
    for (const auto& cn : d->connections_) fed[cn.from_block].push_back(cn.to_block);
    std::vector<int> work;
    for (int b = nb - 1; b >= 0; --b)
      if (!done[b]) work.push_back(b);
    while (!work.empty()) {
      const int b = work.back();
      work.pop_back();
      if (done[b]) continue;
      bool ready = true, any_cont = false, any_fim = false, mixed = false;
      const SampleTime* disc = nullptr;
      for (int i = 0; i < blocks[b]->num_inputs(); ++i) {
        int sb = source[b][i].first;
        if (!done[sb]) { ready = false; break; }
        const SampleTime& s = blocks[sb]->sample_time();
        if (s.is_continuous()) any_cont = true;
        else if (s.is_fixed_in_minor_step()) any_fim = true;
        else if (s.is_discrete()) {
          if (disc && !(*disc == s)) mixed = true;
          disc = &s;
        }
      }
      if (!ready) continue;
      SampleTime st = SampleTime::constant();
      if (any_cont) st = SampleTime::continuous();
      else if (any_fim || mixed) st = SampleTime::fixed_in_minor_step();
      else if (disc) st = *disc;
      blocks[b]->set_sample_time(st);
      done[b] = 1;
      for (int c : fed[b])
        if (!done[c]) work.push_back(c);
    }
    // A loop of inherited blocks with no other driver: evaluate them at every step (always
    // correct for a stateless block).
    for (int b = 0; b < nb; ++b)
      if (!done[b]) blocks[b]->set_sample_time(SampleTime::continuous());

    // Distinct discrete rates and the base tick.
    std::vector<double> times;
    for (int b = 0; b < nb; ++b) {
      const SampleTime& st = blocks[b]->sample_time();
      if (!st.is_discrete()) continue;
      times.push_back(st.period);
      if (st.offset > 0) times.push_back(st.offset);
    }
    DecimalTick dec;  // den = 0: the base is not an exact decimal
    if (!times.empty()) {
      const double smallest = *std::min_element(times.begin(), times.end());
      double base = 0;
      // First as decimals: periods written 0.5 and 0.3 have the exact base 1/10, and tick k is at
      // the double nearest k/10 (5/10 = 0.5, 9/10 = 0.9). The search below would find 0.3/3 =
      // 0.09999999999999999 and put the 0.5 s rate's hits an ulp early (5 of them at
      // 0.49999999999999994), where a step at t = 1 or a join on time would miss them.
      dec = decimal_tick(times, kMaxBaseTicksPerPeriod);
      if (dec.den > 0) {
        d->tick_num_ = dec.num;
        d->tick_den_ = dec.den;
        base = static_cast<double>(dec.num) / static_cast<double>(dec.den);
      }
      for (long long q = 1; q <= kMaxBaseTicksPerPeriod && base == 0; ++q) {
        const double cand = smallest / static_cast<double>(q);
        bool ok = true;
        for (double t : times) {
          // t must be a whole number of ticks up to round-off in t itself (kTickTolerance of
          // t): 0.1 and 0.3 pass, 0.1 and 0.0333333333 (1/30 less 3e-11) do not. A tolerance
          // relative to the tick count instead would grow with q and snap such a period to a
          // nearby one, so that the other rate's hits drift.
          const double n = std::round(t / cand);
          if (n < 1 || std::fabs(t - n * cand) > kTickTolerance * t) { ok = false; break; }
        }
        if (ok) base = cand;
      }
      if (base == 0) {
        // Each distinct period and offset with the block that declares it (else one inheriting it).
        std::string ps, ptr;
        std::vector<double> listed;
        for (double t : times) {
          if (std::find(listed.begin(), listed.end(), t) != listed.end()) continue;
          listed.push_back(t);
          int owner = -1;
          for (int pass = 0; pass < 2 && owner < 0; ++pass)
            for (int b = 0; b < nb && owner < 0; ++b) {
              const SampleTime& st = blocks[b]->sample_time();
              if (st.is_discrete() && (pass == 1 || declared[b]) && (st.period == t || st.offset == t)) owner = b;
            }
          ps += (ps.empty() ? "" : ", ") + format_number(t) + " s";
          if (owner >= 0)
            ps += " (" + who(owner) + "'s " + (blocks[owner]->sample_time().period == t ? "period" : "offset") + ")";
        }
        // The place to point at: the one period or offset of no physical system (below 1e-20 s
        // or above 1e20 s: a subnormal 5e-324 next to 0.01 s) when the others are of one, the
        // likely mistake; otherwise the first block whose period is not the smallest.
        std::vector<double> decades;
        for (double t : listed) decades.push_back(std::fabs(std::log10(t)));
        const auto far = std::max_element(decades.begin(), decades.end());
        double next = 0.0;
        for (auto it = decades.begin(); it != decades.end(); ++it)
          if (it != far) next = std::max(next, *it);
        if (far != decades.end() && listed.size() > 1 && *far > kAbsurdDecades && next <= kAbsurdDecades) {
          const double odd = listed[static_cast<std::size_t>(far - decades.begin())];
          for (int b = 0; b < nb && ptr.empty(); ++b)
            if (declared[b] && blocks[b]->sample_time().is_discrete() &&
                (blocks[b]->sample_time().period == odd || blocks[b]->sample_time().offset == odd))
              ptr = block_ptr(b);
        }
        for (int b = 0; b < nb && ptr.empty(); ++b)
          if (blocks[b]->sample_time().is_discrete() && blocks[b]->sample_time().period != smallest &&
              blocks[b]->sample_time().offset != smallest)
            ptr = block_ptr(b);
        diags.add("sample_time.incommensurate", ptr,
                  "the sample periods and offsets " + ps + " have no common base tick of at least smallest/" +
                      std::to_string(kMaxBaseTicksPerPeriod) + "; use periods that are multiples of a common step");
        diags.throw_if_any();
      }
      d->base_period_ = base;
      // Ticks are counted in 64-bit integers and their times are k * base: a period of more
      // than 2^53 base ticks (1e17 s next to 0.01 s) would overflow or lose exactness (an
      // offset is below its period, checked above).
      for (int b = 0; b < nb && d->base_tick_source_.empty(); ++b) {
        const SampleTime& st = blocks[b]->sample_time();
        if (declared[b] && st.is_discrete() && (st.period == smallest || st.offset == smallest))
          d->base_tick_source_ = who(b) + "'s " + (st.period == smallest ? "period" : "offset") + ", " +
                                 format_number(smallest) + " s";
      }
      // Too many ticks: the slow period is the mistake (1e17 s), or the tick is, when the
      // smallest period is of no physical system (below 1e-20 s: 1e-300 s next to 0.01 s) and
      // the slow one is: then the one message points at the block whose period made the tick.
      int tick_source = -1;
      for (int b = 0; b < nb && tick_source < 0; ++b) {
        const SampleTime& st = blocks[b]->sample_time();
        if (declared[b] && st.is_discrete() && (st.period == smallest || st.offset == smallest)) tick_source = b;
      }
      bool tick_blamed = false;
      for (int b = 0; b < nb; ++b) {
        const SampleTime& st = blocks[b]->sample_time();
        if (st.is_discrete() && !(st.period / base <= kMaxTicks) && tick_source >= 0 &&
            std::fabs(std::log10(smallest)) > kAbsurdDecades && std::fabs(std::log10(st.period)) <= kAbsurdDecades) {
          if (!tick_blamed)
            diags.add("sample_time.invalid", block_ptr(tick_source),
                      d->base_tick_source_ + ", makes the base tick of " + format_number(base) + " s: " + who(b) +
                          "'s period " + format_number(st.period) + " s is " + format_number(st.period / base) +
                          " ticks of it; at most " + format_number(kMaxTicks) + " ticks (use a longer smallest period)");
          tick_blamed = true;
          continue;
        }
        if (st.is_discrete() && !(st.period / base <= kMaxTicks))
          diags.add("sample_time.invalid", block_ptr(b),
                    who(b) + " has sample period " + format_number(st.period) + " s, " + format_number(st.period / base) +
                        " base ticks of " + format_number(base) + " s (the tick follows from " + d->base_tick_source_ +
                        "); at most " + format_number(kMaxTicks) +
                        " ticks (use a shorter period, or a longer smallest period elsewhere)");
      }
      diags.throw_if_any();
    }
    d->block_rate_.assign(nb, kRateContinuous);
    for (int b = 0; b < nb; ++b) {
      const SampleTime& st = blocks[b]->sample_time();
      if (st.is_constant()) { d->block_rate_[b] = kRateConstant; continue; }
      if (st.is_fixed_in_minor_step()) { d->block_rate_[b] = kRateFixedInMinorStep; continue; }
      if (!st.is_discrete()) { d->has_continuous_blocks_ = true; continue; }
      int r = -1;
      for (std::size_t k = 0; k < d->rates_.size(); ++k)
        if (d->rates_[k].period == st.period && d->rates_[k].offset == st.offset) r = static_cast<int>(k);
      if (r < 0) {
        Rate rate;
        rate.period = st.period;
        rate.offset = st.offset;
        rate.period_ticks = dec.den > 0 ? dec.ticks(st.period) : std::llround(st.period / d->base_period_);
        rate.offset_ticks = dec.den > 0 ? dec.ticks(st.offset) : std::llround(st.offset / d->base_period_);
        d->rates_.push_back(rate);
        r = static_cast<int>(d->rates_.size()) - 1;
      }
      d->block_rate_[b] = r;
    }
  }

  // ---- execution order (direct feedthrough) ----
  {
    // edge sb -> b when input i of b feeds an output of b directly
    std::vector<std::vector<std::pair<int, int>>> out_edges(nb);  // (to block, to port)
    std::vector<int> indegree(nb, 0);
    auto feeds = [&](int b, int i) {
      for (int o = 0; o < blocks[b]->num_outputs(); ++o)
        if (blocks[b]->has_direct_feedthrough(i, o)) return true;
      return false;
    };
    for (int b = 0; b < nb; ++b)
      for (int i = 0; i < blocks[b]->num_inputs(); ++i)
        if (feeds(b, i)) {
          out_edges[source[b][i].first].push_back({b, i});
          ++indegree[b];
        }
    std::priority_queue<int, std::vector<int>, std::greater<int>> ready;
    for (int b = 0; b < nb; ++b)
      if (indegree[b] == 0) ready.push(b);
    while (!ready.empty()) {
      int b = ready.top();
      ready.pop();
      d->order_.push_back(b);
      for (auto [t, i] : out_edges[b])
        if (--indegree[t] == 0) ready.push(t);
    }
    if (static_cast<int>(d->order_.size()) != nb) {
      // Every block left has indegree > 0: each lies on or behind a cycle. Walk back along
      // feedthrough edges from one until a block repeats; that is a cycle. Report each once.
      std::vector<char> reported(nb, 0);
      for (int start = 0; start < nb; ++start) {
        if (indegree[start] == 0 || reported[start]) continue;
        std::vector<int> path;             // blocks walked backwards
        std::vector<int> via;              // input port used to step back
        std::map<int, int> seen;
        int b = start;
        while (!seen.count(b)) {
          seen[b] = static_cast<int>(path.size());
          path.push_back(b);
          int step_port = -1;
          for (int i = 0; i < blocks[b]->num_inputs(); ++i)
            if (feeds(b, i) && indegree[source[b][i].first] > 0) { step_port = i; break; }
          via.push_back(step_port);
          b = source[b][step_port].first;
        }
        // cycle: path[seen[b]] ... path.back(), walked against the signal flow
        std::vector<int> cyc(path.begin() + seen[b], path.end());
        std::vector<int> cyc_via(via.begin() + seen[b], via.end());
        bool again = false;
        for (int x : cyc) again = again || reported[x];
        for (int x : cyc) reported[x] = 1;
        if (again) continue;
        std::string text, notes;
        std::string first_ptr;
        // Print along the signal flow: from the last walked block forwards.
        for (int k = static_cast<int>(cyc.size()) - 1; k >= 0; --k) {
          int blk = cyc[k];
          int port = cyc_via[k];
          auto [sb, sp] = source[blk][port];
          if (first_ptr.empty()) first_ptr = source_pointer[blk][port];
          if (text.empty()) text = blocks[sb]->id() + "." + blocks[sb]->output_port(sp).name;
          text += " -> " + blocks[blk]->id() + "." + blocks[blk]->input(port).name;
          int next_out = 0;
          int nxt = k > 0 ? cyc[k - 1] : cyc.back();
          int nxt_port = k > 0 ? cyc_via[k - 1] : cyc_via.back();
          next_out = source[nxt][nxt_port].second;
          text += " -> " + blocks[blk]->id() + "." + blocks[blk]->output_port(next_out).name;
          // The pair on the loop may be declared not to feed through while the input feeds
          // another output: the order is per input (block.h), so say why it still counts.
          if (!blocks[blk]->has_direct_feedthrough(port, next_out))
            for (int o = 0; o < blocks[blk]->num_outputs(); ++o)
              if (blocks[blk]->has_direct_feedthrough(port, o)) {
                notes += "; block '" + blocks[blk]->id() + "' declares that " + blocks[blk]->input(port).name +
                         " does not feed " + blocks[blk]->output_port(next_out).name + ", but it feeds " +
                         blocks[blk]->output_port(o).name +
                         ", and output() computes every output in one call, so the input is needed first";
                break;
              }
        }
        diags.add("algebraic_loop", first_ptr,
                  "algebraic loop: " + text +
                      "; every block on it needs that input to compute its outputs (direct feedthrough)" + notes +
                      ". Break it with a block whose outputs come from its state: a unit_delay, an integrator, a "
                      "strictly proper transfer_function or state_space; or, in your own block, declare that the "
                      "input feeds none of its outputs directly (set_no_direct_feedthrough or set_direct_feedthrough)");
      }
      diags.throw_if_any();
    }
  }

  // ---- recorders ----
  for (int b = 0; b < nb; ++b) {
    const auto* cols = blocks[b]->recorded_columns();
    if (!cols) continue;
    int total = 0;
    for (int i = 0; i < blocks[b]->num_inputs(); ++i) total += d->layouts_[b].input_width[i];
    if (static_cast<int>(cols->size()) != total) {
      diags.add("block.invalid", block_ptr(b), who(b) + " records " + std::to_string(cols->size()) + " columns but its inputs carry " + std::to_string(total) + " values");
      continue;
    }
    d->recorders_.push_back({b, blocks[b]->id(), *cols});
  }
  diags.throw_if_any();
  return d;
}

namespace {
// Which of its block's sample-time parameters a sample_time.* message is about, "period" or
// "offset", or nullptr when it does not tell. The builder's messages are about the block they
// point at ("block 'h' (zero_order_hold) has offset …", "…'s period, 1e-300 s, makes the base
// tick …"), or list each block's value with its kind ("0.01 s (block 'h' (…)'s period)").
const char* sample_time_subject(const BlockSpec& bs, const std::string& message) {
  const std::string who = "block '" + bs.id + "' (" + bs.type + ")";
  if (message.compare(0, who.size(), who) == 0) {
    const std::string rest = message.substr(who.size());
    return rest.rfind(" has offset ", 0) == 0 || rest.rfind("'s offset, ", 0) == 0 ? "offset" : "period";
  }
  const bool period = message.find(who + "'s period") != std::string::npos;
  const bool offset = message.find(who + "'s offset") != std::string::npos;
  if (period == offset) return nullptr;  // neither, or both listed
  return period ? "period" : "offset";
}
}  // namespace

std::unique_ptr<Diagram> build_diagram(const DiagramSpec& spec, const Registry& registry) {
  Diagnostics diags;
  diags.append(spec.deferred);
  DiagramBuilder builder;
  builder.set_name(spec.name);
  builder.set_line_of(spec.line_of);
  std::unordered_map<std::string, std::vector<const ConnectionSpec*>> into;  // by destination block
  std::unordered_map<std::string, std::vector<const ConnectionSpec*>> out_of;  // by source block
  for (const auto& c : spec.connections) {
    into[c.to.block].push_back(&c);
    out_of[c.from.block].push_back(&c);
  }
  for (const auto& h : registry.kept_alive()) builder.keep_alive(h);
  // "block.port" for a connection's source; a connection that names only the block means its
  // only output, named here from the type's documented ports so that a scope's column reads
  // "hold.y" either way (the text as written when the type documents no single output).
  std::unordered_map<std::string, std::string> type_of;
  for (const auto& bs : spec.blocks) type_of.emplace(bs.id, bs.type);
  const auto source_text = [&](const PortRef& from) {
    if (!from.port.empty()) return from.text();
    auto t = type_of.find(from.block);
    const BlockTypeInfo* info = t == type_of.end() ? nullptr : registry.find(t->second);
    if (!info || info->outputs.size() != 1) return from.text();
    const std::string& name = info->outputs[0].name;  // "y"; not a pattern such as "y1 ... yn"
    const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char ch) {
      return std::isalnum(ch) || ch == '_';
    });
    if (plain) return from.block + "." + name;
    return from.text();
  };
  for (const auto& bs : spec.blocks) {
    BlockConfig config;
    config.id = bs.id;
    if (!spec.source.empty()) config.base_dir = spec.source.parent_path();
    if (auto it = into.find(bs.id); it != into.end())
      for (const ConnectionSpec* c : it->second) {
        config.connected_inputs.push_back(c->to.port);
        config.input_sources[c->to.port] = source_text(c->from);
      }
    config.outputs_known = true;
    if (auto it = out_of.find(bs.id); it != out_of.end())
      for (const ConnectionSpec* c : it->second)
        if (std::find(config.connected_outputs.begin(), config.connected_outputs.end(), c->from.port) ==
            config.connected_outputs.end())
          config.connected_outputs.push_back(c->from.port);
    auto block = registry.create(bs.type, std::move(config), bs.params, bs.pointer, diags);
    if (block) builder.add_block(bs.id, std::move(block), bs.pointer);
    else builder.ignore_block(bs.id);
  }
  for (const auto& id : spec.broken_blocks) builder.ignore_block(id);
  for (const auto& id : spec.miswired_blocks) builder.mark_miswired(id);
  // A sample-time message points at the block (the builder knows blocks, not their JSON); when
  // the block's parameters hold the period (or the offset) the message is about, at that.
  std::map<std::string, const BlockSpec*> spec_at;
  for (const auto& bs : spec.blocks) spec_at.emplace(bs.pointer, &bs);
  auto with_lines = [&](std::vector<Diagnostic> list) {
    for (auto& d : list)
      if (d.id.rfind("sample_time.", 0) == 0)
        if (const auto it = spec_at.find(d.pointer); it != spec_at.end() && it->second->params.is_object())
          if (const char* key = sample_time_subject(*it->second, d.message); key && it->second->params.contains(key))
            d.pointer += std::string("/params/") + key;
    if (spec.line_of)
      for (auto& d : list)
        if (d.line == 0 && !d.pointer.empty()) d.line = spec.line_of(d.pointer);
    return DiagramError(std::move(list));
  };
  // Go on after bad blocks: the connections' problems are reported too, in one list.
  for (const auto& d : diags.list()) builder.add_diagnostic(d);
  for (const auto& c : spec.connections) builder.connect(c.from, c.to, c.pointer);
  try {
    return builder.build();
  } catch (const DiagramError& e) {
    throw with_lines(e.diagnostics());
  }
}

}  // namespace blockflow
