#include "plots.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>

#include "blockflow/observer.h"

extern char** environ;

namespace blockflow::cli {

namespace fs = std::filesystem;

namespace {

// The first executable regular file called `name` in the folders of PATH, as an absolute path
// (gnuplot runs in the output folder, where a relative one would mean something else).
std::optional<std::string> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path || !*path) return std::nullopt;
  std::string dirs = path;
  std::size_t start = 0;
  while (start <= dirs.size()) {
    std::size_t colon = dirs.find(':', start);
    if (colon == std::string::npos) colon = dirs.size();
    std::string dir = dirs.substr(start, colon - start);
    if (dir.empty()) dir = ".";  // POSIX: an empty entry is the current folder
    const std::string candidate = dir + "/" + name;
    struct stat st;
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0) {
      std::error_code ec;
      const fs::path absolute = fs::absolute(candidate, ec);
      return ec ? candidate : absolute.string();
    }
    start = colon + 1;
  }
  return std::nullopt;
}

// Writes `text` to `path` through "<path>.tmp" and a rename; "" or what went wrong.
std::string write_atomically(const fs::path& path, const std::string& text) {
  std::error_code ec;
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec) return "cannot create the folder " + path.parent_path().string() + ": " + ec.message();
  }
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      fs::remove(tmp, ec);
      return "cannot write " + tmp.string();
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = "cannot rename " + tmp.string() + ": " + ec.message();
    fs::remove(tmp, ec);
    return why;
  }
  return "";
}

// The last non-empty line of a program's output, for a one-line warning.
std::string last_line(const std::string& text) {
  std::size_t end = text.size();
  while (true) {
    while (end > 0 && (text[end - 1] == '\n' || text[end - 1] == '\r' || text[end - 1] == ' ')) --end;
    if (end == 0) return "";
    std::size_t begin = text.rfind('\n', end - 1);
    begin = begin == std::string::npos ? 0 : begin + 1;
    std::string line = text.substr(begin, end - begin);
    if (line.find_first_not_of(" \t^") != std::string::npos) {  // not gnuplot's "    ^" marker line
      if (line.size() > 300) line = line.substr(0, 300) + "...";
      return line;
    }
    end = begin;
  }
}

struct Finished {
  std::string error;  // could not run it at all
  int status = 0;     // from waitpid
  std::string output; // its stdout and stderr (the last 8 KiB)
};

// Runs `exe args...` in `cwd` with stdin from /dev/null and stdout + stderr captured; no shell.
// When *stop becomes set (SIGINT, SIGTERM) the program is sent SIGTERM.
Finished run_program(const std::string& exe, const fs::path& cwd, const std::vector<std::string>& args,
                     volatile std::sig_atomic_t* stop) {
  Finished f;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    f.error = std::string("cannot make a pipe: ") + std::strerror(errno);
    return f;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    f.error = "cannot start " + exe + ": " + std::strerror(rc);
    return f;
  }
  bool killed = false;
  char buf[4096];
  while (true) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0) {
      f.output.append(buf, static_cast<std::size_t>(n));
      if (f.output.size() > 8192) f.output.erase(0, f.output.size() - 8192);
    } else if (n == 0 || errno != EINTR) {
      break;
    }
    if (stop && *stop) {  // stop it; what it still writes does not matter any more
      ::kill(pid, SIGTERM);
      killed = true;
      break;
    }
  }
  ::close(fds[0]);
  while (::waitpid(pid, &f.status, 0) < 0) {
    if (errno != EINTR) {
      f.error = std::string("cannot wait for gnuplot: ") + std::strerror(errno);
      return f;
    }
    if (stop && *stop && !killed) {
      ::kill(pid, SIGTERM);
      killed = true;
    }
  }
  return f;
}

// Renders one plot: gnuplot draws into "<file>.tmp", which is renamed onto the file only when
// gnuplot succeeded. Returns "" or why there is no image.
std::string render(const std::string& gnuplot, const fs::path& out, const blocks::ScopePlot& plot,
                   volatile std::sig_atomic_t* stop) {
  const std::string tmp = plot.file + ".tmp";
  std::error_code ec;
  fs::remove(out / tmp, ec);
  // "./" so that a name starting with '-' is never read as an option.
  const Finished f = run_program(gnuplot, out, {"-c", "./" + plot.script(), "./" + tmp}, stop);
  auto fail = [&](std::string why) {
    fs::remove(out / tmp, ec);
    return why;
  };
  if (!f.error.empty()) return fail(f.error);
  if (stop && *stop) return fail("interrupted");
  const std::string said = last_line(f.output);
  if (WIFSIGNALED(f.status)) return fail("gnuplot was killed by signal " + std::to_string(WTERMSIG(f.status)));
  if (!WIFEXITED(f.status) || WEXITSTATUS(f.status) != 0)
    return fail("gnuplot exited with status " + std::to_string(WEXITSTATUS(f.status)) + (said.empty() ? "" : ": " + said));
  const auto size = fs::file_size(out / tmp, ec);
  if (ec || size == 0) return fail("gnuplot wrote no image" + (said.empty() ? "" : ": " + said));
  fs::rename(out / tmp, out / plot.file, ec);
  if (ec) return fail("cannot rename " + (out / tmp).string() + ": " + ec.message());
  return "";
}

}  // namespace

// Double quotes with backslash escapes, not single quotes with '' for a quote: gnuplot 5.4 reads
// a single-quoted string that starts with '' (a title "'quoted' title") as an empty string and
// then fails on the rest. Inside double quotes \\ and \" are the characters and \ooo an octal
// byte. A backquote is written \140: gnuplot runs `...` as a shell command even inside double
// quotes, before it reads the escapes ($ and @ are not expanded there). Control characters are
// octal too.
std::string gnuplot_quote(const std::string& s) {
  std::string q = "\"";
  for (unsigned char ch : s) {
    if (ch == '"' || ch == '\\') {
      q += '\\';
      q += static_cast<char>(ch);
    } else if (ch < 0x20 || ch == 0x7f || ch == '`') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", ch);
      q += buf;
    } else {
      q += static_cast<char>(ch);
    }
  }
  return q + "\"";
}

std::vector<PlotJob> collect_plots(const Diagram& diagram, const DiagramSpec& spec, Diagnostics& problems) {
  std::map<std::string, std::string> pointer_of;
  for (const auto& b : spec.blocks) pointer_of[b.id] = b.pointer;
  struct Owner {
    std::string scope;
    int index;
  };
  std::map<std::string, Owner> written;  // image and script paths -> the plot that writes them
  std::vector<PlotJob> jobs;
  for (const auto& r : diagram.recorders()) {
    const auto* scope = dynamic_cast<const blocks::Scope*>(&diagram.block(r.block));
    if (!scope) continue;
    for (std::size_t k = 0; k < scope->plots().size(); ++k) {
      const blocks::ScopePlot& plot = scope->plots()[k];
      PlotJob job;
      job.scope = r.id;
      job.index = static_cast<int>(k);
      job.plot = &plot;
      job.csv = r.id + ".csv";
      for (const auto& name : plot.signals)
        for (std::size_t c = 0; c < r.columns.size(); ++c)
          if (r.columns[c] == name) {
            job.columns.push_back(static_cast<int>(c) + 2);
            break;
          }
      for (const std::string& path : {plot.file, plot.script()}) {
        const auto [it, fresh] = written.emplace(path, Owner{r.id, job.index});
        if (fresh || it->second.scope == r.id) continue;  // within one scope the block refuses it
        const std::string param = "plots/" + std::to_string(k) + "/file";
        const std::string pointer = pointer_of[r.id] + "/params/" + param;
        const std::string what = path == plot.file ? "the image '" + path + "'" : "the script '" + path + "'";
        problems.add("param.value", pointer,
                     "block '" + r.id + "' (scope) parameter '" + param + "': expected a file no other scope's plot writes, got '" +
                         plot.file + "'; " + what + " is also written by scope '" + it->second.scope + "' (plots/" +
                         std::to_string(it->second.index) + ")",
                     spec.line_of ? spec.line_of(pointer) : 0);
        break;
      }
      // A window that starts at or after t_end (a run shortened with --t-end) has nothing to draw:
      // said as such, not as gnuplot's "all points y value undefined".
      if (plot.from && !(*plot.from < spec.simulation.t_end)) {
        char text[160];
        std::snprintf(text, sizeof text, "its window starts at %.12g s, at or after t_end (%.12g s): no rows to draw", *plot.from,
                      spec.simulation.t_end);
        job.empty = text;
      }
      jobs.push_back(std::move(job));
    }
  }
  return jobs;
}

std::string gnuplot_script(const PlotJob& job, const std::string& diagram_name) {
  const blocks::ScopePlot& p = *job.plot;
  std::string s;
  s += "# gnuplot script written by blockflow: plot " + std::to_string(job.index) + " of scope '" + job.scope +
       "' of diagram '" + diagram_name + "'.\n";
  s += "# Draws " + p.file + " from " + job.csv + ". Run it in the output folder: gnuplot " + p.script() + "\n";
  s += "# (gnuplot -c " + p.script() + " OTHER draws into the file OTHER instead.)\n";
  s += "if (ARGC >= 1) { outfile = ARG1 } else { outfile = " + gnuplot_quote(p.file) + " }\n";
  // noenhanced: titles and column names are printed as written ("motor_theta" has no subscript)
  if (p.svg())
    s += "set terminal svg size 1000,500 noenhanced font 'sans,12' background '#ffffff'\n";
  else
    s += "set terminal pngcairo size 1000,500 noenhanced font 'sans,11' background '#ffffff'\n";
  s += "set output outfile\n";
  s += "set datafile separator comma\n";
  s += "set title " + gnuplot_quote(p.title) + "\n";
  s += "set xlabel " + gnuplot_quote(p.xlabel) + "\n";
  s += "set ylabel " + gnuplot_quote(p.ylabel) + "\n";
  if (p.from || p.to)
    s += "set xrange [" + (p.from ? format_double(*p.from) : std::string("*")) + ":" +
         (p.to ? format_double(*p.to) : std::string("*")) + "]\n";
  else
    s += "set autoscale xfix\n";
  s += "set grid\n";
  s += "set key outside right top\n";
  // Each curve is titled by its column of the CSV's header row.
  for (std::size_t i = 0; i < job.columns.size(); ++i) {
    const std::string c = std::to_string(job.columns[i]);
    s += (i == 0 ? "plot " : "     ") + gnuplot_quote(job.csv) + " using 1:" + c + " with lines lw 1.5 title columnheader(" +
         c + ")" + (i + 1 < job.columns.size() ? ", \\\n" : "\n");
  }
  s += "unset output\n";
  return s;
}

nlohmann::json make_plots(const std::vector<PlotJob>& jobs, const fs::path& out, const std::string& diagram_name,
                          const PlotRun& run, volatile std::sig_atomic_t* stop) {
  nlohmann::json list = nlohmann::json::array();
  const std::optional<std::string> gnuplot =
      run.enabled && run.completed && !jobs.empty() ? find_on_path("gnuplot") : std::nullopt;
  std::vector<std::string> waiting;  // scripts written but not run because gnuplot is missing
  int interrupted = 0;
  for (const PlotJob& job : jobs) {
    const blocks::ScopePlot& plot = *job.plot;
    nlohmann::json entry = {{"scope", job.scope}, {"file", plot.file}};
    std::string why;
    bool warn = false;  // a failure worth its own line on stderr
    if (!run.enabled) {
      why = "--no-plots";
      std::error_code ec;
      fs::remove(out / plot.script(), ec);  // no script either: an earlier run's goes
    } else if (std::string error = write_atomically(out / plot.script(), gnuplot_script(job, diagram_name)); !error.empty()) {
      why = "cannot write its gnuplot script: " + error;
      warn = true;
    } else {
      entry["script"] = plot.script();
      if (!run.completed) {
        why = "the run did not complete";
      } else if (stop && *stop) {
        why = "interrupted";
        ++interrupted;
      } else if (!job.empty.empty()) {
        why = job.empty;
        warn = true;
      } else if (!gnuplot) {
        why = "gnuplot not found on PATH";
        waiting.push_back(plot.script());
      } else {
        why = render(*gnuplot, out, plot, stop);
        if (why == "interrupted") ++interrupted;
        else warn = !why.empty();
      }
    }
    const bool rendered = why.empty();
    entry["rendered"] = rendered;
    if (!rendered) {
      entry["why"] = why;
      // An image in the output folder always shows the CSV beside it: an earlier run's goes.
      std::error_code ec;
      fs::remove(out / plot.file, ec);
    }
    if (warn)
      std::fprintf(stderr, "plots: %s (scope '%s', plots/%d) not rendered: %s\n", plot.file.c_str(), job.scope.c_str(),
                   job.index, why.c_str());
    list.push_back(std::move(entry));
  }
  if (!waiting.empty()) {
    std::string run_them;
    const std::size_t shown = std::min<std::size_t>(waiting.size(), 3);
    for (std::size_t i = 0; i < shown; ++i) run_them += (i ? ", " : "") + std::string("'gnuplot ") + waiting[i] + "'";
    if (waiting.size() > shown)
      run_them += " (and the " + std::to_string(waiting.size() - shown) + " other scripts summary.json lists)";
    std::fprintf(stderr,
                 "plots: gnuplot not found; install it with 'sudo apt-get install gnuplot-nox' (tools/run does) and run %s in %s\n",
                 run_them.c_str(), out.string().c_str());
  }
  if (interrupted)
    std::fprintf(stderr, "plots: interrupted; %d plot%s not rendered (their scripts are in %s)\n", interrupted,
                 interrupted == 1 ? "" : "s", out.string().c_str());
  return list;
}

}  // namespace blockflow::cli
