#include "blockflow/registry.h"

#include <algorithm>
#include <cctype>

#include "json_lines.h"
#include "suggest.h"

namespace blockflow {

int input_number(std::string_view port) {
  if (port.size() < 2 || port.size() > 8 || port[0] != 'u' || port[1] == '0') return 0;
  int k = 0;
  for (std::size_t i = 1; i < port.size(); ++i) {
    if (port[i] < '0' || port[i] > '9') return 0;
    k = 10 * k + (port[i] - '0');
  }
  return k;
}

// Absurd numbers (u123456789) and misnamed inputs count none: they are reported as unknown ports.
int BlockConfig::highest_numbered_input() const {
  int best = 0;
  for (const auto& name : connected_inputs) best = std::max(best, input_number(name));
  return best;
}

bool BlockConfig::output_connected(std::string_view port) const {
  if (!outputs_known) return true;
  return std::any_of(connected_outputs.begin(), connected_outputs.end(),
                     [&](const std::string& name) { return name == port || name.empty(); });
}

Registry::~Registry() {
  types_.clear();  // factories first: their code may live in a plugin library kept alive below
  while (!keep_alive_.empty()) keep_alive_.pop_back();
}

void Registry::add(BlockTypeInfo info) {
  info.owner = current_owner_;
  if (info.type.empty()) throw DiagramError("registry.invalid", "", "a block type needs a name (owner " + info.owner + ")");
  // A diagram names the type in "type" and its parameters as keys: identifiers, so that every
  // type can be written and every message quoted unambiguously.
  if (!is_identifier(info.type))
    throw DiagramError("registry.invalid", "",
                       "block type name \"" + info.type + "\" (owner " + info.owner +
                           ") is not an identifier: letters, digits and '_', not starting with a digit");
  if (!info.factory)
    throw DiagramError("registry.invalid", "", "block type '" + info.type + "' (owner " + info.owner + ") has no factory");
  for (std::size_t i = 0; i < info.params.size(); ++i) {
    if (!is_identifier(info.params[i].name))
      throw DiagramError("registry.invalid", "",
                         "block type '" + info.type + "' declares parameter \"" + info.params[i].name + "\", which is not an identifier");
    for (std::size_t j = 0; j < i; ++j)
      if (info.params[i].name == info.params[j].name)
        throw DiagramError("registry.invalid", "",
                           "block type '" + info.type + "' declares parameter '" + info.params[i].name + "' twice");
    const auto& p = info.params[i];
    if (p.default_value) {
      std::string e = check_param_value(p, *p.default_value);
      if (!e.empty())
        throw DiagramError("registry.invalid", "",
                           "block type '" + info.type + "': default of parameter '" + p.name + "' is invalid: " + e);
    }
  }
  auto it = types_.find(info.type);
  if (it != types_.end())
    throw DiagramError("registry.duplicate", "",
                       "block type '" + info.type + "' is registered twice: by " + it->second.owner + " and by " +
                           info.owner);
  std::string name = info.type;
  types_.emplace(std::move(name), std::move(info));
}

void Registry::merge_from(Registry& other) {
  // Check every name first, so that a refused plugin leaves nothing half-registered.
  for (const auto& [name, info] : other.types_) {
    auto it = types_.find(name);
    if (it != types_.end())
      throw DiagramError("registry.duplicate", "",
                         "block type '" + name + "' is registered twice: by " + it->second.owner + " and by " + info.owner);
  }
  types_.merge(other.types_);  // moves the nodes; no name is left behind (none clashed)
  for (auto& h : other.keep_alive_) keep_alive_.push_back(std::move(h));
  other.keep_alive_.clear();
}

const BlockTypeInfo* Registry::find(const std::string& type) const {
  auto it = types_.find(type);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<const BlockTypeInfo*> Registry::types() const {
  std::vector<const BlockTypeInfo*> out;
  for (const auto& [name, info] : types_) out.push_back(&info);
  return out;
}

Params Registry::check_params(const BlockTypeInfo& info, const std::string& block_id, const nlohmann::json& raw,
                              const std::string& pointer, Diagnostics& diags) const {
  nlohmann::json values = nlohmann::json::object();
  const std::string who = "block '" + block_id + "' (" + info.type + ")";
  if (!raw.is_object()) {
    diags.add("diagram.type", pointer, who + ": params must be an object");
    return Params(values);
  }
  for (const auto& item : raw.items()) {
    const std::string& name = item.key();
    const nlohmann::json& value = item.value();
    auto spec = std::find_if(info.params.begin(), info.params.end(), [&](const ParamSpec& p) { return p.name == name; });
    if (spec == info.params.end()) {
      std::string known;
      std::vector<std::string> names;
      for (const auto& p : info.params) {
        known += (known.empty() ? "" : ", ") + p.name;
        names.push_back(p.name);
      }
      diags.add("param.unknown", pointer + "/" + detail::escape_pointer_token(name),  // "a/b" is a~1b
                who + " has no parameter '" + name + "'" + detail::did_you_mean_aside(name, names) + "; known: " +
                    (known.empty() ? "(none)" : known));
      continue;
    }
    std::string e = check_param_value(*spec, value);
    if (!e.empty()) {
      // A sample period (the blocks' common name for one, in seconds) written as Simulink writes it.
      if (name == "period" && spec->unit == "s") {
        if (value.is_number() && value.get<double>() == -1.0)
          e += "; there is no inherited period (Simulink's -1): give the block its own period";
        else if (value.is_array() && value.size() == 2 && value[0].is_number() && value[1].is_number() &&
                 std::any_of(info.params.begin(), info.params.end(), [](const ParamSpec& q) { return q.name == "offset"; }))
          e += "; for Simulink's [period, offset] give the two as \"period\" and \"offset\"";
      }
      std::string unit = spec->unit.empty() ? "" : " [" + spec->unit + "]";
      diags.add("param.type", pointer + "/" + name, who + " parameter '" + name + "'" + unit + ": " + e);
      continue;
    }
    values[name] = value;
  }
  for (const auto& p : info.params) {
    if (values.contains(p.name) || raw.contains(p.name)) continue;
    if (p.default_value) {
      values[p.name] = *p.default_value;
    } else if (!p.optional) {
      std::string unit = p.unit.empty() ? "" : " [" + p.unit + "]";
      diags.add("param.missing", pointer + "/" + p.name,
                who + " needs parameter '" + p.name + "'" + unit + ": " + to_string(p.type) +
                    (p.doc.empty() ? "" : " (" + p.doc + ")"));
    }
  }
  return Params(values);
}

std::string Registry::type_hint(const std::string& type) const {
  std::vector<std::string> names;
  for (const auto& [name, i] : types_) names.push_back(name);
  // The nearest spelling ("dc_moter", "Sine"), else the types that contain the word or are
  // contained in it ("gains"; "lowpass" for a plugin's "lowpass_filter").
  std::string hint = detail::did_you_mean(type, names), near;
  if (hint.empty() && type.size() >= 3) {  // "" or "a" is in every other name
    for (const auto& name : names)
      if (name.find(type) != std::string::npos || type.find(name) != std::string::npos) near += (near.empty() ? "" : ", ") + name;
    if (!near.empty()) hint = "; did you mean: " + near;
  }
  return hint;
}

std::unique_ptr<Block> Registry::create(const std::string& type, BlockConfig config, const nlohmann::json& raw_params,
                                        const std::string& block_pointer, Diagnostics& diags) const {
  const BlockTypeInfo* info = find(type);
  if (!info) {
    diags.add("block.unknown_type", block_pointer + "/type",
              "block '" + config.id + "' has unknown type '" + type + "'" + type_hint(type) +
                  " (`blockflow blocks` lists the types; a plugin's types need the plugin loaded: the diagram's "
                  "\"plugins\" or --plugin)");
    return nullptr;
  }
  const std::size_t before = diags.size();
  config.params = check_params(*info, config.id, raw_params, block_pointer + "/params", diags);
  if (diags.size() != before) return nullptr;
  const std::string who = "block '" + config.id + "' (" + type + ")";
  try {
    std::unique_ptr<Block> block = info->factory(config);
    if (!block) {
      diags.add("block.factory", block_pointer, who + ": the factory of '" + type + "' returned no block");
      return nullptr;
    }
    block->set_identity(config.id, type);
    return block;
  } catch (const ParamError& e) {
    diags.add(e.id(), block_pointer + "/params/" + e.param(), who + " parameter '" + e.param() + "': " + e.what());
  } catch (const BlockError& e) {
    diags.add(e.id(), block_pointer, who + ": " + e.what());
  } catch (const DiagramError& e) {
    for (auto d : e.diagnostics()) {
      if (d.pointer.empty()) d.pointer = block_pointer;
      diags.add(std::move(d));
    }
  } catch (const std::exception& e) {
    diags.add("block.factory", block_pointer, who + ": could not be created: " + e.what());
  } catch (...) {
    diags.add("block.factory", block_pointer, who + ": could not be created: its constructor threw an exception that is not a std::exception");
  }
  return nullptr;
}

}  // namespace blockflow
