// blockflow: run, check and inspect block diagrams.
//   blockflow run D [--out DIR] [--set NAME=VALUE]... [--t-end T] [--no-plots]
//   blockflow validate D [--set ...]
//   blockflow blocks [TYPE]
//   blockflow graph D
//   blockflow plugins [PATH...]
//   blockflow sweep D --values NAME=V1,V2,... [-j N] [--json]
// run, validate, blocks and graph take --plugin PATH (repeatable) to load plugin libraries.
// Exit codes: 0 success; 2 invalid diagram or usage; 3 failure during the run.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <system_error>
#include <utility>

#include "blockflow/diagram_builder.h"
#include "blockflow/errors.h"
#include "blockflow/observer.h"
#include "blockflow/plugin_api.h"
#include "blockflow/plugin_loader.h"
#include "blockflow/registry.h"
#include "blockflow/simulator.h"
#include "blockflow/version.h"
#include "cli_checks.h"
#include "plots.h"
#include "sweep_command.h"
#include "test_command.h"

namespace bf = blockflow;

namespace {

constexpr int kExitOk = 0, kExitInvalid = 2, kExitRun = 3;

bf::Simulator* g_running = nullptr;

extern "C" void on_signal(int) {
  if (g_running) g_running->request_stop();
}

// Set by SIGINT/SIGTERM while the plots are rendered: the running gnuplot is stopped.
volatile std::sig_atomic_t g_plot_stop = 0;

extern "C" void on_plot_signal(int) { g_plot_stop = 1; }

// Without SA_RESTART, so that waiting for gnuplot's output returns and can stop it.
void set_plot_signal_handler(bool on) {
  struct sigaction sa {};
  sa.sa_handler = on ? on_plot_signal : SIG_DFL;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);  // the terminal closed
}

// The temporary files a killed run (SIGKILL, the OOM killer) left in `out`: "<name>.<pid>.tmp"
// or "<name>.<pid>-<n>.tmp" for the names this run writes (its CSVs and summary.json). Called
// with the folder's lock held and before this run makes any file, so every such file is a
// leftover: no run of this machine is writing into the folder.
void remove_stale_temps(const std::filesystem::path& out, const bf::Diagram& diagram) {
  std::vector<std::string> names{"summary.json"};
  for (const auto& r : diagram.recorders()) names.push_back(r.id + ".csv");
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(out, ec)) {
    const std::string f = e.path().filename().string();
    for (const auto& n : names) {
      std::error_code rm;
      if (bf::PendingFile::temp_owner(f, n) > 0 && e.is_regular_file(rm) && !e.is_symlink(rm))
        std::filesystem::remove(e.path(), rm);
    }
  }
}

// Holds an exclusive lock on the output folder for the run's lifetime: a second run into the
// same folder is refused rather than mixing its files with this one's. The lock is the
// kernel's (flock on the folder itself), so it ends with the process, however that ends.
class FolderLock {
 public:
  explicit FolderLock(const std::filesystem::path& dir) {
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) {
      why_ = bf::os_reason(errno);
      return;
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      busy_ = errno == EWOULDBLOCK;
      why_ = busy_ ? "another blockflow run is writing to it" : bf::os_reason(errno);
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  bool held() const { return fd_ >= 0; }
  bool busy() const { return busy_; }  // not held because another process holds it
  const std::string& why() const { return why_; }

 private:
  int fd_ = -1;
  bool busy_ = false;
  std::string why_;
};

void print_diagnostics(const bf::DiagramError& e, const std::string& source) {
  for (const auto& d : e.diagnostics()) std::fprintf(stderr, "%s\n", d.format().c_str());
  std::fprintf(stderr, "%s: %zu error%s\n", source.empty() ? "blockflow" : source.c_str(), e.diagnostics().size(),
               e.diagnostics().size() == 1 ? "" : "s");
}

struct Common {
  std::string diagram;
  std::vector<std::string> sets;
  std::optional<double> t_end;
  std::vector<std::string> plugins;  // --plugin
};

bf::LoadOptions load_options(const Common& c) {
  bf::LoadOptions o;
  for (const auto& s : c.sets) o.overrides.push_back(bf::Override::parse(s));
  o.t_end = c.t_end;
  o.defer_errors = true;  // report every problem of the file at once
  return o;
}

// The built-in block types plus plugins. Not movable: the loader holds the registry.
struct Blocks {
  bf::Registry registry;
  bf::PluginLoader loader{registry};
  bf::Diagnostics problems;  // plugins that failed to load

  explicit Blocks(const std::vector<std::string>& plugin_options, const char* where = "--plugin") {
    bf::register_builtin_blocks(registry);
    for (const auto& p : plugin_options) loader.load({p, {}, where, 0}, problems);
  }
};

// --plugin libraries, then the diagram file, then its "plugins", then the build: every
// problem of all four is reported together, like every problem of a file is.
std::unique_ptr<bf::Diagram> load_and_build(const Common& c, Blocks& b, bf::DiagramSpec& spec) {
  bf::Diagnostics all = b.problems;
  try {
    spec = bf::load_diagram_file(c.diagram, load_options(c));
  } catch (const bf::DiagramError& e) {
    all.append(e.diagnostics());
    all.throw_if_any();
  }
  for (const auto& p : spec.plugins) b.loader.load(p, all);
  std::unique_ptr<bf::Diagram> diagram;
  try {
    diagram = bf::build_diagram(spec, b.registry);
  } catch (const bf::DiagramError& e) {
    all.append(e.diagnostics());
  }
  if (diagram) bf::cli::collect_plots(*diagram, spec, all);  // two scopes' plots writing one file
  all.throw_if_any();
  for (int i = 0; i < diagram->num_blocks(); ++i)  // what each block's sample time resolved to (-v)
    spdlog::debug("block {} ({}): {}", diagram->block(i).id(), diagram->block(i).type(),
                  diagram->block(i).sample_time().describe());
  return diagram;
}


// summary.json is written whole at the end of the run, but its temporary file is made before
// the run (PendingFile::open), so that an output folder that takes no files is found before
// anything is simulated.
void commit_text(bf::PendingFile& file, const std::string& text) {
  file.write(text.data(), text.size());
  if (const int err = file.finish()) {
    file.discard();
    throw bf::RunError("output.io", "writing " + file.temp_path().string() + " failed: " + bf::os_reason(err) + "; " +
                                        file.path().string() + " was not replaced");
  }
  file.rename();
}

std::string seconds_text(double s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", s);
  return buf;
}

// The scopes' CSVs need at least this many bytes: a scope with a period records at least
// floor((t_end - offset) / period) rows (its hits before t_end), one at every major step at
// least t_end / max_step + 1 (no step is longer than max_step), and each value takes at least 2
// bytes (a digit and a separator). A run whose files cannot fit in the output folder's file
// system is refused before it starts: a scope of 1e15 rows would fill the disk for days and then
// fail. A bound from below, against the space this process may use (root's reserve included for
// root), so that no run that fits is refused; one that fits the bound but not the disk fails when
// the disk is full (output.io), with nothing replaced. Not on btrfs, ZFS or bcachefs, which may
// compress the files below any such bound.
void check_output_space(const bf::Diagram& d, const bf::SimulationSettings& s, const std::filesystem::path& out) {
  double total = 0.0, biggest = 0.0, biggest_rows = 0.0;
  const bf::Recorder* big = nullptr;
  for (const auto& r : d.recorders()) {
    const int rate = d.rate_of(r.block);
    double rows = 0.0;
    if (rate >= 0) {
      const bf::Rate& R = d.rates()[static_cast<std::size_t>(rate)];
      rows = R.offset >= s.t_end ? 0.0 : std::floor((s.t_end - R.offset) / R.period);
    } else if (rate == bf::kRateContinuous) {
      rows = std::floor(s.t_end / s.max_step) + 1.0;
    }
    const double bytes = rows * 2.0 * static_cast<double>(r.columns.size() + 1);
    total += bytes;
    if (bytes > biggest) {
      biggest = bytes;
      biggest_rows = rows;
      big = &r;
    }
  }
  if (big == nullptr) return;
  std::filesystem::path at = std::filesystem::absolute(out);  // the folder may not exist yet
  std::error_code ec;
  while (!std::filesystem::exists(at, ec) && at.has_relative_path()) at = at.parent_path();
  struct statfs fs_info {};
  if (::statfs(at.c_str(), &fs_info) != 0) return;
  constexpr unsigned long kBtrfs = 0x9123683E, kZfs = 0x2FC12FC1, kBcachefs = 0xCA451A4E;
  const auto type = static_cast<unsigned long>(fs_info.f_type);
  if (type == kBtrfs || type == kZfs || type == kBcachefs) return;
  const std::filesystem::space_info space = std::filesystem::space(at, ec);
  // A file system of no capacity (/proc) is no disk: that the folder cannot be made there is
  // output.io's to report.
  const double usable = static_cast<double>(::geteuid() == 0 ? space.free : space.available);
  if (ec || space.capacity == 0 || usable >= total) return;
  const auto bytes_text = [](double b) {
    char buf[64];
    if (b < 1e9) std::snprintf(buf, sizeof buf, "%.3g MB", b / 1e6);
    else std::snprintf(buf, sizeof buf, "%.3g GB", b / 1e9);
    return std::string(buf);
  };
  char rows_text[64];
  std::snprintf(rows_text, sizeof rows_text, "%.4g", biggest_rows);
  throw bf::RunError("output.space",
                     "the scopes' CSV files would take at least " + bytes_text(total) + " (scope '" + big->id + "': " +
                         rows_text + " rows of " + std::to_string(big->columns.size() + 1) + " columns), and " +
                         at.string() + " has " + bytes_text(usable) +
                         " free; shorten t_end, give the scope a longer period, or record fewer signals");
}

int cmd_run(const Common& c, const std::string& out_opt, bool quiet, bool no_plots) {
  Blocks blocks(c.plugins);
  bf::DiagramSpec spec;
  std::unique_ptr<bf::Diagram> diagram;
  try {
    diagram = load_and_build(c, blocks, spec);
  } catch (const bf::DiagramError& e) {
    print_diagnostics(e, c.diagram);
    return kExitInvalid;
  }
  spdlog::debug("{}: {} blocks, {} connections, {} continuous states, {} discrete states, {} signal values",
                spec.name, diagram->num_blocks(), diagram->connections().size(), diagram->continuous_state_size(),
                diagram->discrete_state_size(), diagram->signal_size());
  for (const auto& r : diagram->rates())
    spdlog::debug("rate: period {} s, offset {} s ({} base ticks of {} s)", r.period, r.offset, r.period_ticks,
                  diagram->base_period());
  {
    std::string order;
    for (int b : diagram->execution_order()) order += (order.empty() ? "" : " ") + diagram->block(b).id();
    spdlog::debug("execution order: {}", order);
  }
  const std::filesystem::path out = out_opt.empty() ? std::filesystem::path("out") / spec.name : std::filesystem::path(out_opt);
  std::unique_ptr<bf::Simulator> sim;
  try {
    sim = std::make_unique<bf::Simulator>(*diagram, spec.simulation);
  } catch (const bf::DiagramError& e) {
    print_diagnostics(e, c.diagram);
    return kExitInvalid;
  } catch (const bf::RunError& e) {  // compiled mode's compiler (run.compile)
    std::fprintf(stderr, "%s\nblockflow: nothing was run and no file was written or replaced\n", e.format().c_str());
    return kExitRun;
  }
  spdlog::debug("solver {}, max_step {} s, t_end {} s, output {}", spec.simulation.solver, sim->settings().max_step,
                spec.simulation.t_end, out.string());
  // The output folder and every file's temporary file are made before time starts: a folder
  // that cannot be made or written to is an error now, with nothing simulated and nothing on
  // disk replaced.
  bf::CsvObserver csv(out);
  bf::PendingFile summary_file(out / "summary.json");
  std::unique_ptr<FolderLock> lock;
  try {
    // The folder's lock first, then what a killed run left, then this run's files. A folder
    // that cannot be made or locked for another reason is csv.open's to report.
    check_output_space(*diagram, sim->settings(), out);
    std::error_code made;
    std::filesystem::create_directories(out, made);
    if (std::filesystem::is_directory(out, made)) {
      lock = std::make_unique<FolderLock>(out);
      if (!lock->held() && lock->busy())
        throw bf::RunError("output.busy", "cannot write to " + out.string() + ": " + lock->why());
      if (lock->held()) remove_stale_temps(out, *diagram);
    }
    csv.open(*diagram);
    summary_file.open();
  } catch (const bf::RunError& e) {
    csv.discard();
    std::fprintf(stderr, "%s\nblockflow: nothing was run and no file was written or replaced\n", e.format().c_str());
    return kExitRun;
  }
  sim->add_observer(&csv);

  const auto start = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const bool tty = !quiet && isatty(STDERR_FILENO);
  bool progress_shown = false;
  double last_print = 0.0;
  if (tty) {
    sim->set_progress_callback([&](double t) {
      const double w = wall();
      if (w < 1.0 || w - last_print < 0.2) return;
      last_print = w;
      progress_shown = true;
      std::fprintf(stderr, "\r  t = %.6g / %.6g s (%3.0f%%)  %.1f s wall ", t, spec.simulation.t_end,
                   100.0 * t / spec.simulation.t_end, w);
      std::fflush(stderr);
    });
  }

  g_running = sim.get();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);
  std::string error;
  int code = kExitOk;
  try {
    sim->run();
    if (sim->stopped()) {
      error = bf::RunError("run.interrupted", "interrupted at t = " + std::to_string(sim->context().t) + " s").format();
      code = kExitRun;
    }
  } catch (const bf::RunError& e) {
    error = e.format();
    code = kExitRun;
  } catch (const std::exception& e) {
    error = std::string("error[run.failed] ") + e.what();
    code = kExitRun;
  } catch (...) {
    error = "error[run.failed] an exception that is not a std::exception";
    code = kExitRun;
  }
  g_running = nullptr;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::signal(SIGHUP, SIG_DFL);
  const double wall_s = wall();
  if (progress_shown) std::fprintf(stderr, "\r%60s\r", "");

  nlohmann::json summary = {
      {"diagram", spec.name},
      {"source", spec.source.string()},
      {"completed", code == kExitOk},
      {"t_end", spec.simulation.t_end},
      {"t_reached", sim->context().t},
      {"steps", sim->steps()},
      {"major_steps", sim->major_steps()},
      {"solver", spec.simulation.solver},
      {"max_step", sim->settings().max_step},
      {"wall_s", wall_s},
      {"metrics", nlohmann::json::object()},
  };
  // A block whose report_metrics() throws loses its own metrics, not the others' nor the run's
  // completion; the run still exits 3 with the error.
  std::optional<bf::RunError> metrics_failure;
  for (const auto& [name, value] : sim->metrics(&metrics_failure))
    summary["metrics"][name] = std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
  if (metrics_failure) {
    if (error.empty()) error = metrics_failure->format();
    code = kExitRun;
  }
  nlohmann::json scopes = nlohmann::json::object();
  for (const auto& r : diagram->recorders()) scopes[r.id] = r.id + ".csv";
  summary["scopes"] = scopes;
  if (!error.empty()) summary["error"] = error;
  try {
    // Every row written is a finished step, also after a failure. An earlier run's summary.json
    // goes once the new CSVs are complete and before they are renamed in: the folder never
    // holds this run's CSVs with another run's summary.
    csv.commit([&] {
      std::error_code ec;
      std::filesystem::remove(out / "summary.json", ec);
    });
  } catch (const bf::RunError& e) {
    // A write that failed while time ran fails again here: its own message says it all.
    if (!error.empty()) std::fprintf(stderr, "%s\n", error.c_str());
    if (error.find("error[output.io]") == std::string::npos) std::fprintf(stderr, "%s\n", e.format().c_str());
    return kExitRun;
  }
  // Plots only read committed CSVs; a plot that fails is a warning, never a failed run.
  bf::Diagnostics ignored;  // load_and_build reported these already
  const auto plot_jobs = bf::cli::collect_plots(*diagram, spec, ignored);
  g_plot_stop = 0;
  set_plot_signal_handler(true);
  summary["plots"] = bf::cli::make_plots(plot_jobs, out, spec.name, {!no_plots, code == kExitOk}, &g_plot_stop);
  set_plot_signal_handler(false);
  // Interrupted while drawing: the run is complete and kept, but not every plot is drawn.
  const bool plots_interrupted = g_plot_stop && code == kExitOk;
  if (plots_interrupted)
    summary["error"] = bf::RunError("run.interrupted", "interrupted while drawing the plots; the run is complete").format();
  try {
    commit_text(summary_file, summary.dump(2) + "\n");
  } catch (const bf::RunError& e) {
    if (!error.empty()) std::fprintf(stderr, "%s\n", error.c_str());
    std::fprintf(stderr, "%s\n", e.format().c_str());
    std::fprintf(stderr, "blockflow: the CSV files in %s/ are this run's; it has no summary.json\n", out.string().c_str());
    return kExitRun;
  }
  if (plots_interrupted) {
    std::fprintf(stderr, "blockflow: interrupted while drawing the plots; the run is complete and its CSV files are in %s/ "
                         "(summary.json's \"plots\" says which plots were drawn)\n", out.string().c_str());
    return kExitRun;
  }
  if (code != kExitOk && metrics_failure && summary["completed"] == true) {
    // The run itself completed; only a block's metrics are missing (summary.json says so too).
    std::fprintf(stderr, "%s\n", error.c_str());
    std::fprintf(stderr, "blockflow: the run completed and its CSV files are in %s/; that block's metrics are missing from "
                         "summary.json (\"completed\": true, \"error\" names it)\n", out.string().c_str());
    return code;
  }
  if (code != kExitOk) {
    std::fprintf(stderr, "%s\n", error.c_str());
    // The rows of every finished major step are written: up to t when interrupted, or when the
    // integration from t failed; before t when a computation at t failed.
    std::fprintf(stderr, "blockflow: the run did not complete; the rows of its finished steps are in %s/ (summary.json: \"completed\": false)\n",
                 out.string().c_str());
    return code;
  }
  // A metric with no value (an mse whose window saw no r != 0: a window after the run's end, a
  // zero reference) is null in summary.json: said here too, so that it is not missed.
  for (const auto& [name, value] : summary["metrics"].items())
    if (value.is_null())
      std::fprintf(stderr, "note: metric '%s' has no value (null in summary.json): its block saw nothing to measure "
                           "in this run (an mse: no sample with r != 0 in its window, which may begin after the run's end)\n",
                   name.c_str());
  if (!quiet)
    std::printf("%s: %lld steps, %s s simulated in %s s wall -> %s/\n", spec.name.c_str(), sim->steps(),
                seconds_text(sim->context().t).c_str(), seconds_text(wall_s).c_str(), out.string().c_str());
  return kExitOk;
}

int cmd_validate(const Common& c) {
  Blocks blocks(c.plugins);
  try {
    bf::DiagramSpec spec;
    auto diagram = load_and_build(c, blocks, spec);
    bf::Simulator sim(*diagram, spec.simulation);  // checks the simulation settings too
    std::string rates;
    for (const auto& r : diagram->rates())
      rates += (rates.empty() ? "" : ", ") + seconds_text(r.period) + " s" +
               (r.offset != 0.0 ? " (offset " + seconds_text(r.offset) + " s)" : "");
    std::printf("%s: valid: %d blocks, %zu connections, %d continuous states, discrete rates: %s\n", spec.name.c_str(),
                diagram->num_blocks(), diagram->connections().size(), diagram->continuous_state_size(),
                rates.empty() ? "none" : rates.c_str());
    return kExitOk;
  } catch (const bf::DiagramError& e) {
    print_diagnostics(e, c.diagram);
    return kExitInvalid;
  } catch (const bf::RunError& e) {  // compiled mode's compiler (run.compile): the diagram is valid
    std::fprintf(stderr, "%s\n", e.format().c_str());
    return kExitRun;
  }
}

std::string default_text(const bf::ParamSpec& p) {
  if (p.default_value) return p.default_value->dump();
  return p.optional ? "(optional)" : "(required)";
}

// The block reference (docs/blocks.md is this output; a test keeps them equal).
void print_markdown(const bf::Registry& registry) {
  std::printf("# Block reference\n\n");
  std::printf("Generated by `blockflow blocks --markdown` from the registry's parameter schemas; do not edit by hand.\n");
  std::printf("Port widths: `n` means inherited from the connected signal.\n");
  std::string category;
  std::vector<const bf::BlockTypeInfo*> sorted = registry.types();
  std::stable_sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->category < b->category; });
  for (const auto* info : sorted) {
    if (info->category != category) {
      category = info->category;
      std::printf("\n## %s\n", category.c_str());
    }
    std::printf("\n### `%s`\n\n%s\n\n", info->type.c_str(), info->doc.c_str());
    auto ports = [](const char* title, const std::vector<bf::PortDoc>& ps) {
      if (ps.empty()) {
        std::printf("%s: none.\n\n", title);
        return;
      }
      std::printf("| %s | width | meaning |\n|---|---|---|\n", title);
      for (const auto& p : ps) std::printf("| `%s` | %s | %s |\n", p.name.c_str(), p.width.c_str(), p.doc.c_str());
      std::printf("\n");
    };
    ports("input", info->inputs);
    ports("output", info->outputs);
    if (info->params.empty()) {
      std::printf("Parameters: none.\n");
      continue;
    }
    std::printf("| parameter | type | default | unit | constraint | meaning |\n|---|---|---|---|---|---|\n");
    for (const auto& p : info->params) {
      std::string def = default_text(p);
      std::printf("| `%s` | %s | `%s` | %s | %s | %s |\n", p.name.c_str(), bf::to_string(p.type), def.c_str(),
                  p.unit.empty() ? "" : p.unit.c_str(), p.constraint.describe().c_str(), p.doc.c_str());
    }
  }
}

// The first sentence of a block type's doc, for the one-line list: it ends at a line break or at
// ". " before a capital letter, so that "eq. (14)" or "u2 ..." do not cut it short.
std::string first_sentence(const std::string& doc) {
  std::size_t end = doc.find('\n');
  for (std::size_t i = doc.find(". "); i != std::string::npos && i < end; i = doc.find(". ", i + 1))
    if (i + 2 < doc.size() && std::isupper(static_cast<unsigned char>(doc[i + 2]))) {
      end = i;
      break;
    }
  return doc.substr(0, end);
}

int cmd_blocks(const std::string& type, bool markdown, const std::vector<std::string>& plugins) {
  Blocks blocks(plugins);
  if (!blocks.problems.empty()) {
    print_diagnostics(bf::DiagramError(blocks.problems.list()), "");
    return kExitInvalid;
  }
  const bf::Registry& registry = blocks.registry;
  if (markdown) {
    print_markdown(registry);
    return kExitOk;
  }
  if (type.empty()) {
    int width = 18, category_width = 11;  // columns as wide as the longest name
    for (const auto* info : registry.types()) {
      width = std::max(width, static_cast<int>(info->type.size()));
      category_width = std::max(category_width, static_cast<int>(info->category.size()));
    }
    for (const auto* info : registry.types()) {
      std::string first = first_sentence(info->doc);
      std::string from = info->owner == "builtin" ? "" : "  [" + info->owner + "]";
      std::printf("%-*s %-*s %s%s\n", width, info->type.c_str(), category_width, info->category.c_str(), first.c_str(),
                  from.c_str());
    }
    return kExitOk;
  }
  const bf::BlockTypeInfo* info = registry.find(type);
  if (!info) {
    std::fprintf(stderr, "error[block.unknown_type] no block type '%s'%s (`blockflow blocks` lists them%s)\n", type.c_str(),
                 registry.type_hint(type).c_str(),
                 plugins.empty() ? "; a plugin's types need its library: blockflow blocks --plugin LIB" : "");
    return kExitInvalid;
  }
  std::printf("%s (%s, from %s)\n\n%s\n\n", info->type.c_str(), info->category.c_str(), info->owner.c_str(), info->doc.c_str());
  auto ports = [](const char* title, const std::vector<bf::PortDoc>& ps) {
    std::printf("%s:\n", title);
    if (ps.empty()) std::printf("  (none)\n");
    for (const auto& p : ps) std::printf("  %-12s width %-10s %s\n", p.name.c_str(), p.width.c_str(), p.doc.c_str());
  };
  ports("inputs", info->inputs);
  ports("outputs", info->outputs);
  std::printf("parameters:\n");
  if (info->params.empty()) std::printf("  (none)\n");
  for (const auto& p : info->params) {
    std::string c = p.constraint.describe();
    std::string line = "  " + p.name + "  " + bf::to_string(p.type) + ", default " + default_text(p);
    if (!p.unit.empty()) line += ", unit " + p.unit;
    if (!c.empty()) line += ", " + c;
    std::printf("%s\n      %s\n", line.c_str(), p.doc.c_str());
  }
  return kExitOk;
}

std::string dot_escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') o += '\\';
    o += ch;
  }
  return o;
}

int cmd_graph(const Common& c) {
  Blocks blocks(c.plugins);
  try {
    bf::DiagramSpec spec;
    auto d = load_and_build(c, blocks, spec);
    std::printf("digraph \"%s\" {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n", dot_escape(spec.name).c_str());
    for (int b = 0; b < d->num_blocks(); ++b) {
      const auto& blk = d->block(b);
      std::printf("  \"%s\" [label=\"%s\\n(%s)\"];\n", dot_escape(blk.id()).c_str(), dot_escape(blk.id()).c_str(),
                  dot_escape(blk.type()).c_str());
    }
    for (const auto& cn : d->connections()) {
      const auto& f = d->block(cn.from_block);
      const auto& t = d->block(cn.to_block);
      std::printf("  \"%s\" -> \"%s\" [label=\"%s -> %s (%d)\"];\n", dot_escape(f.id()).c_str(), dot_escape(t.id()).c_str(),
                  dot_escape(f.output_port(cn.from_port).name).c_str(), dot_escape(t.input(cn.to_port).name).c_str(),
                  d->layout(cn.from_block).output_width[cn.from_port]);
    }
    std::printf("}\n");
    return kExitOk;
  } catch (const bf::DiagramError& e) {
    print_diagnostics(e, c.diagram);
    return kExitInvalid;
  }
}

// Without paths: every *.so in the BLOCKFLOW_PLUGIN_PATH folders, so that one can see what
// the names without a '/' would load. Each library is loaded on its own; a failure is reported
// and the next one is tried.
int cmd_plugins(const std::vector<std::string>& paths) {
  bf::Registry registry;
  bf::register_builtin_blocks(registry);
  bf::PluginLoader loader(registry);
  std::printf("blockflow %s, plugin API %u, built with %s\n", BLOCKFLOW_VERSION, BLOCKFLOW_PLUGIN_API_VERSION,
              bf::engine_build_fingerprint());
  std::vector<std::string> libs = paths;
  if (libs.empty()) {
    if (loader.search_path().empty()) {
      std::printf("BLOCKFLOW_PLUGIN_PATH is not set; give plugin libraries as arguments: blockflow plugins PATH...\n");
      return kExitOk;
    }
    for (const auto& dir : loader.search_path()) {
      std::error_code ec;
      std::vector<std::string> found;
      for (const auto& e : std::filesystem::directory_iterator(dir, ec))
        if (e.path().extension() == ".so") found.push_back((e.path().is_absolute() ? e.path() : std::filesystem::absolute(e.path())).string());
      std::sort(found.begin(), found.end());
      libs.insert(libs.end(), found.begin(), found.end());
    }
    if (libs.empty()) std::printf("no .so files in BLOCKFLOW_PLUGIN_PATH (%s)\n", std::getenv("BLOCKFLOW_PLUGIN_PATH"));
  }
  bf::Diagnostics problems;
  std::size_t shown = 0;
  for (const auto& lib : libs) {
    loader.load({lib, {}, "(command line)", 0}, problems);
    for (; shown < loader.loaded().size(); ++shown) {
      const auto& p = loader.loaded()[shown];
      std::printf("%s %s  %s\n", p.name.c_str(), p.version.c_str(), p.library.string().c_str());
      if (p.types.empty()) std::printf("  (no block types)\n");
      for (const auto& t : p.types) {
        const auto* info = registry.find(t);
        std::printf("  %-18s %s\n", t.c_str(), info->category.c_str());
      }
    }
  }
  if (!problems.empty()) {
    std::fflush(stdout);  // what loaded, then what did not, also when both go to one pipe
    print_diagnostics(bf::DiagramError(problems.list()), "blockflow plugins");
    return kExitInvalid;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"blockflow: a block-diagram simulation engine"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("blockflow ") + BLOCKFLOW_VERSION);

  Common run_c, val_c, graph_c;
  std::string out;
  bool quiet = false;
  bool no_plots = false;
  auto add_common = [](CLI::App* sub, Common& c) {
    sub->add_option("diagram", c.diagram, "diagram file (.json)")->required();
    sub->add_option("--set", c.sets, "override a parameter: NAME=VALUE (diagram parameter), BLOCK.PARAM=VALUE, or simulation.KEY=VALUE")
        ->take_all();
    sub->add_option("--t-end", c.t_end, "override simulation.t_end (s)")->check(bf::cli::finite_seconds());
    // allow_extra_args(false): one library per --plugin, so `run --plugin x.so d.json` keeps d.json as the diagram
    sub->add_option("--plugin", c.plugins, "load a plugin library (a path, or a file name in BLOCKFLOW_PLUGIN_PATH); repeatable")
        ->take_all()
        ->allow_extra_args(false);
  };
  auto* run = app.add_subcommand("run", "run a diagram; writes one CSV per scope and summary.json");
  add_common(run, run_c);
  run->add_option("--out", out, "output folder (default out/<diagram name>/)")->check(bf::cli::non_empty("a folder"));
  run->add_flag("-q,--quiet", quiet, "print nothing on success");
  run->add_flag("--no-plots", no_plots, "write no plot scripts and render no images (a scope's plots parameter)");
  auto* validate = app.add_subcommand("validate", "check a diagram as run would, without running it");
  add_common(validate, val_c);
  std::string type;
  auto* blocks = app.add_subcommand("blocks", "list the block types, or describe one");
  blocks->add_option("type", type, "block type")->check(bf::cli::non_empty("a block type"));
  bool markdown = false;
  blocks->add_flag("--markdown", markdown, "print the whole block reference as Markdown (docs/blocks.md)");
  std::vector<std::string> blocks_plugins;
  blocks->add_option("--plugin", blocks_plugins, "load a plugin library (a path, or a file name in BLOCKFLOW_PLUGIN_PATH); repeatable")
      ->take_all()
      ->allow_extra_args(false);
  std::vector<std::string> plugin_paths;
  auto* plugins = app.add_subcommand("plugins", "load plugin libraries and list their block types, or why they failed");
  plugins->add_option("paths", plugin_paths, "plugin libraries (default: every .so in the BLOCKFLOW_PLUGIN_PATH folders)");
  auto* graph = app.add_subcommand("graph", "print the diagram as Graphviz DOT");
  add_common(graph, graph_c);
  bf::cli::TestOptions test_options;
  bf::cli::add_test_command(app, test_options);
  bf::cli::SweepOptions sweep_options;
  bf::cli::add_sweep_command(app, sweep_options);

  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "log what the engine built (block order, rates, solver) on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // In the format of every other problem, so that scripts can read one format. A mistyped
    // command is named as such (CLI11 would only say that a subcommand is required).
    // Only a word in the command's place (after nothing but -v), not the value of a misplaced
    // option such as `--t-end 2 run`, whose own error CLI11 gives.
    std::string message = e.what();
    for (int i = 1; i < argc; ++i) {
      const std::string word = argv[i];
      if (word == "-v" || word == "--verbose") continue;
      if (!word.empty() && word[0] == '-' && message == "A subcommand is required") {
        // `blockflow --bogus`: the option before any command is the mistake to name.
        message = "unknown option '" + bf::printable_text(word) + "' before the command; the options there are -h, --help, "
                  "--version, -v, --verbose";
        break;
      }
      if (word.empty() || word[0] == '-') break;
      std::string names;
      bool known = false;
      for (const auto* sub : app.get_subcommands({})) {
        known = known || sub->get_name() == word;
        names += (names.empty() ? "" : ", ") + sub->get_name();
      }
      if (!known) message = "unknown command '" + bf::printable_text(word) + "'; the commands are: " + names;
      break;
    }
    std::fprintf(stderr, "error[cli.usage] %s\nRun with --help for more information.\n", message.c_str());
    return kExitInvalid;
  }
  auto logger = spdlog::stderr_color_mt("blockflow");
  logger->set_pattern("[%n] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::warn);
  // A closed pipe on standard output is an error to report, not a signal that kills the run
  // before it removes its temporary files.
  std::signal(SIGPIPE, SIG_IGN);
  // For the commands whose product is what they print (graph, blocks, plugins, sweep), it must have
  // reached standard output: `blockflow graph D > /dev/full` is an error. A reader that closed
  // the pipe early (`| head`) took what it wanted: no message, the command's own exit code.
  // The other commands' product is their files and exit code; their status line is not checked.
  const auto stdout_checked = [](int code) {
    errno = 0;
    if (std::fflush(stdout) == 0 && !std::ferror(stdout)) return code;
    const int err = errno ? errno : EIO;
    if (err == EPIPE) return code;
    std::fprintf(stderr, "error[output.io] writing to standard output failed: %s\n", bf::os_reason(err).c_str());
    return code == kExitOk ? kExitRun : code;
  };
  try {
    if (*run) return cmd_run(run_c, out, quiet, no_plots);
    if (*validate) return cmd_validate(val_c);
    if (*blocks) return stdout_checked(cmd_blocks(type, markdown, blocks_plugins));
    if (*plugins) return stdout_checked(cmd_plugins(plugin_paths));
    if (*graph) return stdout_checked(cmd_graph(graph_c));
    if (app.got_subcommand("test")) return bf::cli::run_test_command(test_options);
    if (app.got_subcommand("sweep")) return stdout_checked(bf::cli::run_sweep_command(sweep_options));  // writes no file
  } catch (const bf::DiagramError& e) {
    print_diagnostics(e, "");
    return kExitInvalid;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error[internal] %s\n", e.what());
    return kExitRun;
  } catch (...) {
    std::fprintf(stderr, "error[internal] an exception that is not a std::exception\n");
    return kExitRun;
  }
  return kExitInvalid;
}
