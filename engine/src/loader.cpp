// Diagram file -> DiagramSpec. Checks the file's structure (keys, types, versions, ids, the
// syntax of port references, $parameter references); the Registry and the DiagramBuilder check
// the rest. Every problem is collected before anything is thrown.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <regex>
#include <set>
#include <sstream>

#include "blockflow/block.h"
#include "blockflow/diagram_spec.h"
#include "json_lines.h"
#include "suggest.h"

namespace blockflow {

namespace {

using nlohmann::json;
using detail::escape_pointer_token;

constexpr std::size_t kMaxBlocks = 1'000'000;
constexpr std::size_t kMaxFileBytes = 256u << 20;  // 256 MiB
constexpr int kMaxDepth = 100;                     // nesting of arrays and objects

bool is_alpha(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// [A-Za-z_][A-Za-z0-9_]*, at most 128 characters

// [A-Za-z0-9_][A-Za-z0-9_.-]*, at most 128 characters: safe as a folder name
bool is_safe_name(const std::string& s) {
  if (s.empty() || s.size() > 128 || !(is_alpha(s[0]) || is_digit(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return is_alpha(c) || is_digit(c) || c == '.' || c == '-'; });
}

// Whether `pointer` is one of `values` or inside one of them.
bool at_or_inside(const std::string& pointer, const std::vector<std::string>& values) {
  for (const std::string& v : values)
    if (pointer.compare(0, v.size(), v) == 0 && (pointer.size() == v.size() || pointer[v.size()] == '/')) return true;
  return false;
}

// Why is_safe_name(s) is false, for diagram.name.
std::string name_problem(const std::string& s) {
  const std::string rule = "the name is used as a folder name: 1 to 128 letters, digits, '_', '-', '.', the first a letter, digit or '_'";
  if (s.empty()) return rule + "; got an empty name";
  if (s.size() > 128) return rule + "; got a name of " + std::to_string(s.size()) + " characters";
  if (s[0] == '.' || s[0] == '-') return rule + "; got " + json(s).dump(-1, ' ', false, json::error_handler_t::replace) + ", which starts with '" + s[0] + "'";
  return rule + "; got " + json(s).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string type_name(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "number";
    case json::value_t::string: return "string";
    case json::value_t::array: return "array";
    case json::value_t::object: return "object";
    default: return "value";
  }
}

std::string suggest(const std::string& word, const std::vector<std::string>& known) { return detail::did_you_mean(word, known); }

std::string list(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

class Loader {
 public:
  Loader(const std::string& text, std::string source) : text_(text), source_(std::move(source)) {}

  // The line (from 1) of byte `at` of the text.
  int line_at(std::size_t at) const {
    const auto end = text_.begin() + static_cast<std::ptrdiff_t>(std::min(at, text_.size()));
    return 1 + static_cast<int>(std::count(text_.begin(), end, '\n'));
  }

  DiagramSpec load(const LoadOptions& options) {
    DiagramSpec spec;
    json doc;
    if (text_.size() > kMaxFileBytes) {
      add("json.too_large", "", "the file is " + std::to_string(text_.size() >> 20) + " MiB; diagrams are limited to " +
                                    std::to_string(kMaxFileBytes >> 20) + " MiB");
      diags_.throw_if_any();
    }
    // Scanned before parsing: nesting beyond any diagram's need is refused before the
    // recursive steps below (parameter resolution, copies) could exhaust the stack.
    lines_ = detail::JsonLines(text_, 5);
    if (lines_.depth() > kMaxDepth) {
      diags_.add("json.too_deep", "", source_ + " nests arrays and objects " + std::to_string(lines_.depth()) +
                                          " levels deep; diagrams are limited to " + std::to_string(kMaxDepth),
                 lines_.depth_line());
      diags_.throw_if_any();
    }
    // The JSON parser stops at a NUL byte as at the end of the text: a file with a diagram, a
    // NUL and anything after it would pass. A diagram is text; a NUL is never in one.
    if (const auto nul = text_.find('\0'); nul != std::string::npos) {
      // UTF-16 (an editor's "Unicode") puts a NUL beside every ASCII letter, often after a BOM.
      const bool utf16 = text_.size() >= 2 && (text_.compare(0, 2, "\xff\xfe") == 0 || text_.compare(0, 2, "\xfe\xff") == 0 ||
                                               nul <= 1);
      diags_.add("json.parse", "", source_ + " is not valid JSON: a NUL byte (\\x00) at byte " + std::to_string(nul + 1) +
                                      (utf16 ? "; the file looks like UTF-16 or UTF-32: save it as UTF-8" : "; a diagram is text"),
                 line_at(nul));
      diags_.throw_if_any();
    }
    try {
      doc = json::parse(text_);
    } catch (const json::out_of_range& e) {
      // a number too large for a double (1e400): "number overflow parsing '1e400'"; the
      // exception has no position, so the line is that of the number's first appearance
      std::string what = e.what();
      auto pos = what.find("] ");
      if (pos != std::string::npos) what = what.substr(pos + 2);
      int line = 0;
      const auto open = what.find('\''), close = what.rfind('\'');
      if (open != std::string::npos && close > open + 1)
        if (const auto at = text_.find(what.substr(open + 1, close - open - 1)); at != std::string::npos) line = line_at(at);
      diags_.add("json.parse", "", source_ + " is not usable JSON: " + what + " (the largest number is about 1.8e308)", line);
      diags_.throw_if_any();
    } catch (const json::parse_error& e) {
      // e.byte is the offset of the error; turn it into a line for the message.
      const int line = line_at(e.byte);
      std::string what = e.what();
      auto pos = what.find("] ");
      if (pos != std::string::npos) what = what.substr(pos + 2);
      // "parse error at line 3, column 14: syntax error ..." -> keep the column, the line is
      // the diagnostic's own field
      static const std::regex at_line("parse error at line [0-9]+, (column [0-9]+): ");
      what = std::regex_replace(what, at_line, "$1: ");
      std::string printable;  // the offending bytes may not be text
      for (unsigned char ch : what) {
        if (ch >= 0x20 && ch < 0x7f) {
          printable += static_cast<char>(ch);
        } else {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02x", ch);
          printable += buf;
        }
      }
      diags_.add("json.parse", "", source_ + " is not valid JSON: " + printable, line);
      diags_.throw_if_any();
    }
    for (const auto& d : lines_.duplicates())
      diags_.add("json.duplicate_key", d.pointer,
                 "this key appears twice in the same object; only one may be given (JSON readers differ on which wins)",
                 d.line);

    if (!doc.is_object()) {
      add("diagram.type", "", "a diagram file must hold a JSON object, got " + type_name(doc));
      diags_.throw_if_any();
    }
    apply_overrides(doc, options);
    diags_.throw_if_any();

    static const std::vector<std::string> top_keys = {"$schema",    "blockflow", "name",        "description", "parameters",
                                                      "simulation", "blocks",    "connections", "plugins",     "ui",
                                                      "test",       "expect"};
    check_keys(doc, "", top_keys, "the diagram");

    // --- version ---
    if (!doc.contains("blockflow")) {
      add("diagram.version", "", "missing \"blockflow\": the format version, expected \"blockflow\": 1");
    } else if (const json& v = doc["blockflow"]; !v.is_number_integer() && !v.is_number_unsigned()) {
      add("diagram.version", "/blockflow", "expected the format version as an integer (1), got " + type_name(v));
    } else if (v.get<long long>() != kDiagramFormatVersion) {
      add("diagram.version", "/blockflow",
          "this file is written for diagram format " + v.dump() + "; this blockflow reads format " +
              std::to_string(kDiagramFormatVersion));
      diags_.throw_if_any();  // a different format: nothing else can be trusted
    }

    // --- name, description ---
    if (doc.contains("name")) {
      const json& n = doc["name"];
      if (!n.is_string()) add("diagram.type", "/name", "expected a string, got " + type_name(n));
      else if (!is_safe_name(n.get<std::string>()))
        add("diagram.name", "/name", name_problem(n.get<std::string>()));
      else spec.name = n.get<std::string>();
    }
    if (spec.name.empty()) {
      // The file's stem, made a valid name: every other character becomes '_' ("my lag.json"
      // runs into out/my_lag/).
      std::string stem = std::filesystem::path(source_).stem().string();
      for (char& c : stem)
        if (!(is_alpha(c) || is_digit(c) || c == '.' || c == '-')) c = '_';
      if (stem.size() > 128) stem.resize(128);
      spec.name = is_safe_name(stem) ? stem : "diagram";
    }
    if (doc.contains("description")) {
      if (!doc["description"].is_string()) add("diagram.type", "/description", "expected a string, got " + type_name(doc["description"]));
      else spec.description = doc["description"].get<std::string>();
    }

    // --- parameters ---
    if (doc.contains("parameters")) {
      const json& p = doc["parameters"];
      if (!p.is_object()) {
        add("diagram.type", "/parameters", "expected an object of name: value, got " + type_name(p));
      } else {
        for (const auto& [name, value] : p.items()) {
          const std::string ptr = "/parameters/" + escape_pointer_token(name);
          if (!is_identifier(name)) add("diagram.parameter", ptr, "parameter names are identifiers (letters, digits, '_'), got \"" + name + "\"");
          if (value.is_null() || value.is_object())
            add("diagram.parameter", ptr, "expected a number, string, boolean or array, got " + type_name(value));
          else if (value.is_string() && is_reference(value.get<std::string>()))
            add("diagram.parameter", ptr, "a diagram parameter cannot refer to another (" + value.get<std::string>() + ")");
        }
        spec.parameters = p;
      }
    }

    // --- plugins: read here, loaded by the caller (the registry must have them before building) ---
    if (doc.contains("plugins")) {
      const json& ps = doc["plugins"];
      if (!ps.is_array()) {
        add("diagram.type", "/plugins", "expected an array of plugin library paths, got " + type_name(ps));
      } else {
        for (std::size_t i = 0; i < ps.size(); ++i) {
          const std::string ptr = "/plugins/" + std::to_string(i);
          if (!ps[i].is_string() || ps[i].get<std::string>().empty()) {
            add("diagram.type", ptr,
                "expected a plugin library: a path (\"build/libmyblocks.so\", relative to the diagram's folder) or a "
                "file name looked up in BLOCKFLOW_PLUGIN_PATH, got " + (ps[i].is_string() ? std::string("\"\"") : type_name(ps[i])));
            continue;
          }
          spec.plugins.push_back({ps[i].get<std::string>(), {}, ptr, lines_.line(ptr)});
        }
      }
    }

    // --- simulation ---
    if (!doc.contains("simulation")) {
      add("diagram.missing", "", "missing \"simulation\": expected an object with at least \"t_end\" (s)");
    } else {
      read_simulation(doc["simulation"], spec);
    }

    // --- blocks ---
    std::map<std::string, std::string> ids;  // id -> pointer
    if (!doc.contains("blocks")) {
      add("diagram.missing", "", "missing \"blocks\": expected an array of blocks");
    } else if (!doc["blocks"].is_array()) {
      add("diagram.type", "/blocks", "expected an array of blocks, got " + type_name(doc["blocks"]));
    } else if (doc["blocks"].empty()) {
      add("diagram.empty", "/blocks", "the diagram has no blocks");
    } else if (doc["blocks"].size() > kMaxBlocks) {
      add("diagram.too_large", "/blocks", "at most " + std::to_string(kMaxBlocks) + " blocks, got " + std::to_string(doc["blocks"].size()));
    } else {
      const json& blocks = doc["blocks"];
      for (std::size_t i = 0; i < blocks.size(); ++i) {
        const std::string ptr = "/blocks/" + std::to_string(i);
        const json& b = blocks[i];
        if (!b.is_object()) {
          add("diagram.type", ptr, "expected a block object {\"id\", \"type\", \"params\"}, got " + type_name(b));
          continue;
        }
        const std::size_t diags_of_block = diags_.size();
        check_keys(b, ptr, {"id", "type", "params", "description", "ui"}, "a block");
        const std::size_t diags_before = diags_.size();
        BlockSpec bs;
        bs.pointer = ptr;
        bs.line = lines_.line(ptr);
        bool ok = true;
        if (!b.contains("id")) { add("diagram.missing", ptr, "the block has no \"id\""); ok = false; }
        else if (!b["id"].is_string()) { add("diagram.type", ptr + "/id", "expected a string, got " + type_name(b["id"])); ok = false; }
        else {
          bs.id = b["id"].get<std::string>();
          if (!is_identifier(bs.id)) {
            add("block.bad_id", ptr + "/id",
                "block ids are identifiers (a letter or '_', then letters, digits, '_'; at most 128), got " + b["id"].dump());
            ok = false;
          } else if (auto [it, inserted] = ids.emplace(bs.id, ptr); !inserted) {
            add("block.duplicate_id", ptr + "/id", "this id is already used by " + it->second);
            ok = false;
          }
        }
        const std::string who = bs.id.empty() ? "the block" : "block '" + bs.id + "'";
        if (!b.contains("type")) { add("diagram.missing", ptr, who + " has no \"type\""); ok = false; }
        else if (!b["type"].is_string()) { add("diagram.type", ptr + "/type", "expected a string, got " + type_name(b["type"])); ok = false; }
        else bs.type = b["type"].get<std::string>();
        if (b.contains("description") && !b["description"].is_string())
          add("diagram.type", ptr + "/description", "expected a string, got " + type_name(b["description"]));
        if (b.contains("params")) {
          if (!b["params"].is_object()) {
            add("diagram.type", ptr + "/params", "expected an object of name: value, got " + type_name(b["params"]));
            ok = false;
          } else {
            bs.params = resolve(b["params"], ptr + "/params", spec.parameters);
          }
        }
        // Every message about the block names it, as the builder's do.
        // Not with an id refused as one (too long, control characters): its own message says so.
        if (is_identifier(bs.id))
          diags_.prefix_since(diags_of_block, "block '" + bs.id + "'" + (bs.type.empty() ? "" : " (" + bs.type + ")") + ": ",
                              "block '" + bs.id + "'");
        if (ok && diags_.size() == diags_before) spec.blocks.push_back(std::move(bs));
        else if (!bs.id.empty()) spec.broken_blocks.push_back(bs.id);
      }
    }

    // --- connections ---
    if (doc.contains("connections")) {
      const json& cs = doc["connections"];
      if (!cs.is_array()) {
        add("diagram.type", "/connections", "expected an array of {\"from\": \"block.port\", \"to\": \"block.port\"}, got " + type_name(cs));
      } else {
        for (std::size_t i = 0; i < cs.size(); ++i) {
          const std::string ptr = "/connections/" + std::to_string(i);
          const json& c = cs[i];
          if (!c.is_object()) {
            add("diagram.type", ptr, "expected {\"from\": \"block.port\", \"to\": \"block.port\"}, got " + type_name(c));
            continue;
          }
          check_keys(c, ptr, {"from", "to", "ui"}, "a connection");
          ConnectionSpec cspec;
          cspec.pointer = ptr;
          cspec.line = lines_.line(ptr);
          bool ok = read_port_ref(c, "from", ptr, cspec.from);
          ok = read_port_ref(c, "to", ptr, cspec.to) && ok;
          if (ok) spec.connections.push_back(std::move(cspec));
          // A connection dropped for its own error still meant to feed its target: the target's
          // inputs are not also reported unconnected (one mistake, one message).
          else if (is_identifier(cspec.to.block)) spec.miswired_blocks.push_back(cspec.to.block);
        }
      }
    }

    // "test" and "expect" belong to `blockflow test` (regression.h), which checks their contents.
    for (const char* key : {"test", "expect"})
      if (doc.contains(key) && !doc[key].is_object())
        add("diagram.type", std::string("/") + key, "expected an object, got " + type_name(doc[key]));

    if (!options.defer_errors) diags_.throw_if_any();
    spec.deferred = diags_.list();
    spec.source = source_;
    spec.document = std::move(doc);
    auto lines = std::make_shared<detail::JsonLines>(std::move(lines_));
    // A value given on the command line is in no line of the file: a message about it, or
    // about anything inside it, gives no line.
    spec.line_of = [lines, overridden = overridden_](const std::string& pointer) {
      return at_or_inside(pointer, overridden) ? 0 : lines->line(pointer);
    };
    return spec;
  }

 private:
  void add(std::string id, std::string pointer, std::string message) {
    int line = at_or_inside(pointer, overridden_) ? 0 : lines_.line(pointer);
    diags_.add(std::move(id), std::move(pointer), std::move(message), line);
  }

  static bool is_reference(const std::string& s) { return s.size() > 1 && s[0] == '$' && s[1] != '$'; }

  void check_keys(const json& obj, const std::string& ptr, const std::vector<std::string>& allowed, const std::string& what) {
    for (const auto& [key, value] : obj.items()) {
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      add("diagram.unknown_key", ptr + "/" + escape_pointer_token(key),
          "unknown key \"" + key + "\" in " + what + suggest(key, allowed) + " (allowed: " + list(allowed) + ")");
    }
  }

  // A diagram parameter's value as used: "$$..." strings in it are the literal "$..." (as
  // anywhere else in the file; a parameter cannot refer to another).
  static json literal(const json& v) {
    if (v.is_string()) {
      const std::string& s = v.get_ref<const std::string&>();
      return s.size() > 1 && s[0] == '$' && s[1] == '$' ? json(s.substr(1)) : v;
    }
    if (v.is_array()) {
      json out = json::array();
      for (const auto& x : v) out.push_back(literal(x));
      return out;
    }
    return v;
  }

  // Replaces every "$name" string by the diagram parameter; "$$..." is a literal "$...".
  json resolve(const json& v, const std::string& ptr, const json& params) {
    if (v.is_string()) {
      const std::string s = v.get<std::string>();
      if (s.size() > 1 && s[0] == '$' && s[1] == '$') return s.substr(1);
      if (is_reference(s)) {
        const std::string name = s.substr(1);
        if (params.is_object() && params.contains(name)) return literal(params[name]);
        std::vector<std::string> known;
        if (params.is_object())
          for (const auto& [k, x] : params.items()) known.push_back(k);
        add("param.unresolved", ptr,
            "\"" + s + "\" refers to diagram parameter '" + name + "', which is not defined" + suggest(name, known) +
                (known.empty() ? " (the diagram has no \"parameters\")" : " (defined: " + list(known) + ")"));
        return v;
      }
      return v;
    }
    if (v.is_array()) {
      json out = json::array();
      for (std::size_t i = 0; i < v.size(); ++i) out.push_back(resolve(v[i], ptr + "/" + std::to_string(i), params));
      return out;
    }
    if (v.is_object()) {
      json out = json::object();
      for (const auto& [k, x] : v.items()) out[k] = resolve(x, ptr + "/" + escape_pointer_token(k), params);
      return out;
    }
    return v;
  }

  void read_simulation(const json& sim_raw, DiagramSpec& spec) {
    if (!sim_raw.is_object()) {
      add("diagram.type", "/simulation", "expected an object with \"t_end\", \"solver\", ..., got " + type_name(sim_raw));
      return;
    }
    check_keys(sim_raw, "/simulation", {"t_end", "solver", "max_step", "rtol", "atol", "min_step", "initial_step", "compiled"},
               "\"simulation\"");
    const json sim = resolve(sim_raw, "/simulation", spec.parameters);
    SimulationSettings& s = spec.simulation;
    auto number = [&](const char* key, double& out, bool required, const char* unit) {
      const std::string ptr = std::string("/simulation/") + key;
      if (!sim.contains(key)) {
        if (required) add("diagram.missing", "/simulation", std::string("missing \"") + key + "\": expected a number > 0 (" + unit + ")");
        return;
      }
      const json& v = sim[key];
      if (!v.is_number()) {
        add("sim.value", ptr, std::string("expected a number > 0 (") + unit + "), got " + (v.is_null() ? std::string("null") : type_name(v) + " " + v.dump()));
        return;
      }
      double x = v.get<double>();
      if (!std::isfinite(x) || x <= 0.0) {
        add("sim.value", ptr, std::string("expected a number > 0 (") + unit + "), got " + v.dump());
        return;
      }
      out = x;
    };
    number("t_end", s.t_end, true, "s");
    number("max_step", s.max_step, false, "s");
    number("rtol", s.rtol, false, "relative tolerance");
    number("atol", s.atol, false, "absolute tolerance");
    number("min_step", s.min_step, false, "s");
    number("initial_step", s.initial_step, false, "s");
    if (sim.contains("solver")) {
      static const std::vector<std::string> solvers = {"euler", "rk4", "dopri45"};
      const json& v = sim["solver"];
      // MATLAB's and Simulink's names of the same methods.
      struct Alias {
        const char *name, *ours, *method;
      };
      static const Alias aliases[] = {{"ode45", "dopri45", "Dormand-Prince 5(4)"},
                                      {"rk45", "dopri45", "Dormand-Prince 5(4)"},
                                      {"dopri5", "dopri45", "Dormand-Prince 5(4)"},
                                      {"ode4", "rk4", "the classical Runge-Kutta"},
                                      {"ode1", "euler", "forward Euler"}};
      const auto hint = [&](const std::string& name) {
        for (const Alias& a : aliases)
          if (name == a.name) return "; " + name + "'s method, " + a.method + ", is '" + a.ours + "' here";
        return suggest(name, solvers);
      };
      if (!v.is_string() || std::find(solvers.begin(), solvers.end(), v.get<std::string>()) == solvers.end())
        add("sim.solver", "/simulation/solver",
            "expected one of: " + list(solvers) + ", got " + v.dump() + (v.is_string() ? hint(v.get<std::string>()) : ""));
      else s.solver = v.get<std::string>();
    }
    if (sim.contains("compiled")) {
      const json& v = sim["compiled"];
      if (!v.is_boolean())
        add("sim.value", "/simulation/compiled", "expected true or false, got " + (v.is_null() ? std::string("null") : type_name(v) + " " + v.dump()));
      else s.compiled = v.get<bool>();
    }
    if (s.max_step > 0 && s.min_step > 0 && s.min_step > s.max_step)
      add("sim.value", "/simulation/min_step", "min_step must not exceed max_step");
  }

  bool read_port_ref(const json& c, const char* key, const std::string& ptr, PortRef& out) {
    const std::string p = ptr + "/" + key;
    if (!c.contains(key)) {
      add("diagram.missing", ptr, std::string("the connection has no \"") + key + "\": expected \"block.port\"");
      return false;
    }
    if (!c[key].is_string()) {
      add("diagram.type", p, "expected \"block.port\", got " + type_name(c[key]));
      return false;
    }
    const std::string s = c[key].get<std::string>();
    const auto dot = s.find('.');
    out.block = s.substr(0, dot);
    out.port = dot == std::string::npos ? "" : s.substr(dot + 1);
    if (!is_identifier(out.block) || (dot != std::string::npos && !is_identifier(out.port))) {
      // "e.2", Simulink's port numbering: ports have names here.
      const bool numbered = !out.port.empty() && out.port.find_first_not_of("0123456789") == std::string::npos;
      add("connect.syntax", p,
          "expected \"block.port\" (or \"block\" for a block with one port), got \"" + s + "\"" +
              (numbered && is_identifier(out.block)
                   ? "; ports are named, not numbered: write the port's name (a sum's second input is u2, a "
                     "demux's first output y1; `blockflow blocks TYPE` lists a type's ports)"
                   : ""));
      return false;
    }
    return true;
  }

  void apply_overrides(json& doc, const LoadOptions& options) {
    for (const Override& o : options.overrides) {
      const auto dot = o.target.find('.');
      if (dot == std::string::npos) {
        if (!doc.contains("parameters") || !doc["parameters"].is_object() || !doc["parameters"].contains(o.target)) {
          std::vector<std::string> known;
          if (doc.contains("parameters") && doc["parameters"].is_object())
            for (const auto& [k, v] : doc["parameters"].items()) known.push_back(k);
          diags_.add("cli.set", "/parameters",
                     o.option + " " + o.target + ": the diagram has no parameter '" + o.target + "'" + suggest(o.target, known) +
                         (known.empty() ? "" : " (defined: " + list(known) + ")") + "; use " + o.option + " block.param=value for a block's");
          continue;
        }
        doc["parameters"][o.target] = o.value;
        overridden_.push_back("/parameters/" + escape_pointer_token(o.target));
        continue;
      }
      const std::string id = o.target.substr(0, dot), name = o.target.substr(dot + 1);
      json* target = nullptr;
      std::size_t index = 0;
      if (doc.contains("blocks") && doc["blocks"].is_array())
        for (std::size_t i = 0; i < doc["blocks"].size(); ++i) {
          json& b = doc["blocks"][i];
          if (b.is_object() && b.contains("id") && b["id"] == id) {
            target = &b;
            index = i;
          }
        }
      if (!target && id == "simulation") {
        // A "simulation" that is not an object stays as it is, to be reported (diagram.type).
        if (!doc.contains("simulation")) doc["simulation"] = json::object();
        if (doc["simulation"].is_object()) {
          doc["simulation"][name] = o.value;
          overridden_.push_back("/simulation/" + escape_pointer_token(name));
        }
        continue;
      }
      if (!target) {
        diags_.add("cli.set", "/blocks", o.option + " " + o.target + ": the diagram has no block '" + id + "'");
        continue;
      }
      if (!target->contains("params") || !(*target)["params"].is_object()) (*target)["params"] = json::object();
      (*target)["params"][name] = o.value;
      overridden_.push_back("/blocks/" + std::to_string(index) + "/params/" + escape_pointer_token(name));
    }
    if (options.t_end) {
      if (!std::isfinite(*options.t_end)) {
        std::ostringstream os;
        os << *options.t_end;
        diags_.add("sim.value", "/simulation/t_end", "--t-end must be a finite number > 0, got " + os.str());
        return;
      }
      if (!doc.contains("simulation")) doc["simulation"] = json::object();
      if (doc["simulation"].is_object()) {
        doc["simulation"]["t_end"] = *options.t_end;
        overridden_.push_back("/simulation/t_end");
      }
    }
  }

  const std::string& text_;
  std::string source_;
  detail::JsonLines lines_;
  Diagnostics diags_;
  std::vector<std::string> overridden_;  // pointers of the values the overrides replaced
};

}  // namespace

Override Override::parse(const std::string& text, const std::string& option) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw DiagramError("cli.set", option, "expected NAME=VALUE or BLOCK.PARAM=VALUE, got \"" + text + "\"");
  Override o;
  o.target = text.substr(0, eq);
  o.option = option;
  const std::string value = text.substr(eq + 1);
  // The file's limits hold for a value given on the command line too: nesting is checked
  // before the value is parsed (a value 20 000 levels deep would exhaust the stack).
  const detail::JsonLines scan(value, 0);
  if (scan.depth() > kMaxDepth)
    throw DiagramError("json.too_deep", option, o.target + ": the value nests arrays and objects " + std::to_string(scan.depth()) +
                                                " levels deep; values are limited to " + std::to_string(kMaxDepth));
  if (!scan.duplicates().empty())
    throw DiagramError("json.duplicate_key", option,
                       o.target + ": the value has the key at " + scan.duplicates().front().pointer +
                           " twice; only one may be given (JSON readers differ on which wins)");
  try {
    o.value = nlohmann::json::parse(value);
  } catch (const nlohmann::json::parse_error&) {
    o.value = value;  // not JSON: a string, which must be text as a file's strings must
    try {
      (void)o.value.dump();
    } catch (const nlohmann::json::type_error&) {
      throw DiagramError("cli.set", option, o.target + ": the value is not valid UTF-8 text");
    }
  } catch (const nlohmann::json::out_of_range&) {
    throw DiagramError("cli.set", option, o.target + ": " + value + " is a number too large for a double");
  }
  return o;
}

DiagramSpec parse_diagram(const std::string& text, const std::string& source_name, const LoadOptions& options) {
  return Loader(text, source_name).load(options);
}

DiagramSpec load_diagram_file(const std::filesystem::path& path, const LoadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    if (std::filesystem::is_directory(path, ec))
      throw DiagramError("file.read", "", path.string() + ": is a folder; expected a diagram file");
    if (std::filesystem::exists(path, ec))
      throw DiagramError("file.read", "", path.string() + ": is not a regular file; expected a diagram file");
    throw DiagramError("file.not_found", "", path.string() + ": no such file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DiagramError("file.read", "", path.string() + ": cannot be read");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxFileBytes)
    throw DiagramError("json.too_large", "", path.string() + " is " + std::to_string(size >> 20) +
                                                 " MiB; diagrams are limited to " + std::to_string(kMaxFileBytes >> 20) + " MiB");
  std::ostringstream os;
  os << in.rdbuf();
  DiagramSpec spec = parse_diagram(os.str(), path.string(), options);
  spec.source = path;
  // Relative plugin paths are relative to the diagram's folder, wherever blockflow is run from.
  const std::filesystem::path folder = std::filesystem::absolute(path, ec).parent_path();
  for (auto& p : spec.plugins) p.base = folder;
  return spec;
}

}  // namespace blockflow
