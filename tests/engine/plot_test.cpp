// `blockflow run` and a scope's plots: the gnuplot scripts, the PNG and SVG images, a run
// without gnuplot or with a failing one, --no-plots, and plot files two scopes would share.
// The tests that need a real gnuplot skip when it is not installed (tools/test installs it).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_util.h"

namespace blockflow::testing {
namespace {

namespace fs = std::filesystem;

bool gnuplot_installed() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

#define SKIP_WITHOUT_GNUPLOT()                                                                  \
  if (!gnuplot_installed())                                                                     \
  GTEST_SKIP() << "gnuplot is not installed (sudo apt-get install gnuplot-nox; tools/test does); " \
                  "this test renders a real image"

// The blockflow CLI with PATH set to `path`; exit code, stdout + stderr in *output.
int run_cli_with_path(const std::string& path, const std::string& args, std::string* output) {
  return run_shell("PATH='" + path + "' " + std::string(BLOCKFLOW_CLI) + " " + args, output);
}

// Files under `dir` whose name ends in ".tmp": a run must leave none.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".tmp") found.push_back(e.path().string());
  return found;
}

std::uint32_t big_endian(const std::string& s, std::size_t at) {
  return (std::uint32_t(static_cast<unsigned char>(s[at])) << 24) | (std::uint32_t(static_cast<unsigned char>(s[at + 1])) << 16) |
         (std::uint32_t(static_cast<unsigned char>(s[at + 2])) << 8) | std::uint32_t(static_cast<unsigned char>(s[at + 3]));
}

// A small XML reader, enough to tell that a file is well-formed XML and to collect its text:
// declarations, comments, CDATA, elements with quoted attributes, entity and character references.
struct Xml {
  bool ok = false;
  std::string error, root;
  std::vector<std::string> texts;  // every non-blank text node, decoded
};

std::string utf8(unsigned long cp) {
  std::string s;
  if (cp < 0x80) {
    s += static_cast<char>(cp);
  } else if (cp < 0x800) {
    s += static_cast<char>(0xc0 | (cp >> 6));
    s += static_cast<char>(0x80 | (cp & 0x3f));
  } else if (cp < 0x10000) {
    s += static_cast<char>(0xe0 | (cp >> 12));
    s += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    s += static_cast<char>(0x80 | (cp & 0x3f));
  } else {
    s += static_cast<char>(0xf0 | (cp >> 18));
    s += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
    s += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    s += static_cast<char>(0x80 | (cp & 0x3f));
  }
  return s;
}

Xml parse_xml(const std::string& s) {
  Xml x;
  std::vector<std::string> open;
  std::size_t i = 0;
  auto fail = [&](const std::string& why) {
    x.error = why + " at byte " + std::to_string(i);
    return x;
  };
  auto skip_to = [&](const char* end) {
    const std::size_t at = s.find(end, i);
    if (at == std::string::npos) return false;
    i = at + std::strlen(end);
    return true;
  };
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  auto name_char = [&](char c) { return !space(c) && c != '/' && c != '>' && c != '=' && c != '<'; };
  while (i < s.size()) {
    if (s[i] != '<') {
      std::string text;
      while (i < s.size() && s[i] != '<') {
        if (s[i] != '&') {
          text += s[i++];
          continue;
        }
        const std::size_t semi = s.find(';', i);
        if (semi == std::string::npos) return fail("unterminated reference");
        const std::string ref = s.substr(i + 1, semi - i - 1);
        if (ref == "lt") text += '<';
        else if (ref == "gt") text += '>';
        else if (ref == "amp") text += '&';
        else if (ref == "quot") text += '"';
        else if (ref == "apos") text += '\'';
        else if (ref.size() > 2 && ref[0] == '#' && ref[1] == 'x') text += utf8(std::stoul(ref.substr(2), nullptr, 16));
        else if (ref.size() > 1 && ref[0] == '#') text += utf8(std::stoul(ref.substr(1)));
        else return fail("unknown entity &" + ref + ";");
        i = semi + 1;
      }
      if (text.find_first_not_of(" \t\r\n") == std::string::npos) continue;
      if (open.empty()) return fail("text outside the root element");
      const std::size_t b = text.find_first_not_of(" \t\r\n"), e = text.find_last_not_of(" \t\r\n");
      x.texts.push_back(text.substr(b, e - b + 1));
      continue;
    }
    if (s.compare(i, 2, "<?") == 0) {
      if (!skip_to("?>")) return fail("unterminated <?");
    } else if (s.compare(i, 4, "<!--") == 0) {
      if (!skip_to("-->")) return fail("unterminated comment");
    } else if (s.compare(i, 9, "<![CDATA[") == 0) {
      const std::size_t start = i + 9;
      if (!skip_to("]]>")) return fail("unterminated CDATA");
      if (open.empty()) return fail("CDATA outside the root element");
      x.texts.push_back(s.substr(start, i - 3 - start));
    } else if (s.compare(i, 2, "<!") == 0) {
      if (!skip_to(">")) return fail("unterminated <!");
    } else if (s.compare(i, 2, "</") == 0) {
      i += 2;
      std::string name;
      while (i < s.size() && name_char(s[i])) name += s[i++];
      while (i < s.size() && space(s[i])) ++i;
      if (i >= s.size() || s[i] != '>') return fail("bad end tag </" + name);
      ++i;
      if (open.empty() || open.back() != name) return fail("</" + name + "> does not close <" + (open.empty() ? "" : open.back()) + ">");
      open.pop_back();
    } else {
      ++i;
      std::string name;
      while (i < s.size() && name_char(s[i])) name += s[i++];
      if (name.empty()) return fail("element without a name");
      if (open.empty()) {
        if (!x.root.empty()) return fail("a second root element <" + name + ">");
        x.root = name;
      }
      bool closed = false;
      while (true) {
        while (i < s.size() && space(s[i])) ++i;
        if (i >= s.size()) return fail("unterminated <" + name);
        if (s[i] == '>') {
          ++i;
          break;
        }
        if (s.compare(i, 2, "/>") == 0) {
          i += 2;
          closed = true;
          break;
        }
        std::string attribute;
        while (i < s.size() && name_char(s[i])) attribute += s[i++];
        while (i < s.size() && space(s[i])) ++i;
        if (attribute.empty() || i >= s.size() || s[i] != '=') return fail("bad attribute in <" + name);
        ++i;
        while (i < s.size() && space(s[i])) ++i;
        if (i >= s.size() || (s[i] != '"' && s[i] != '\'')) return fail("unquoted attribute " + attribute);
        const std::size_t end = s.find(s[i], i + 1);
        if (end == std::string::npos || s.substr(i + 1, end - i - 1).find('<') != std::string::npos)
          return fail("bad value of attribute " + attribute);
        i = end + 1;
      }
      if (!closed) open.push_back(name);
    }
  }
  if (!open.empty()) return fail("<" + open.back() + "> is never closed");
  if (x.root.empty()) return fail("no root element");
  x.ok = true;
  return x;
}

bool has_text(const Xml& x, const std::string& text) {
  return std::find(x.texts.begin(), x.texts.end(), text) != x.texts.end();
}

class Plots : public TempFolderTest {
 protected:
  void SetUp() override {
    TempFolderTest::SetUp();
    fs::create_directories(dir_ / "empty-bin");
  }
  // A 20 V sine and its zero-order hold, recorded every 0.01 s for 1 s, with these plots.
  std::string diagram(const std::string& plots) {
    return write("d.json", R"J({"blockflow": 1, "name": "plots_demo",
      "simulation": {"t_end": 1.0, "solver": "rk4", "max_step": 0.001},
      "blocks": [{"id": "src", "type": "sine", "params": {"amplitude": 20, "frequency": 1}},
                 {"id": "hold", "type": "zero_order_hold", "params": {"period": 0.01}},
                 {"id": "log", "type": "scope", "params": {"period": 0.01, "labels": ["motor_theta", "load angle (rad)"],
                  "plots": )J" + plots + R"J(}}],
      "connections": [{"from": "src.y", "to": "log.u1"}, {"from": "src.y", "to": "hold.u"}, {"from": "hold.y", "to": "log.u2"}]})J");
  }
  nlohmann::json summary_plots() { return nlohmann::json::parse(slurp(out() / "summary.json")).at("plots"); }
  fs::path out() const { return dir_ / "out"; }
  std::string out_arg() const { return " --out " + out().string(); }
};

TEST_F(Plots, PngHasTheSignatureAndTheSize) {
  SKIP_WITHOUT_GNUPLOT();
  const auto d = diagram(R"J([{"file": "log.png", "title": "sine and its hold", "ylabel": "voltage (V)"}])J");
  std::string said;
  ASSERT_EQ(run_cli("run " + d + out_arg(), &said), 0) << said;
  EXPECT_EQ(said.find("plots:"), std::string::npos) << said;  // no warning
  const std::string png = slurp(out() / "log.png");
  ASSERT_GE(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(big_endian(png, 8), 13u);  // the IHDR chunk comes first: length 13
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(big_endian(png, 16), 1000u);  // width
  EXPECT_EQ(big_endian(png, 20), 500u);   // height
  EXPECT_GT(png.size(), 5000u) << "an image with curves, axes and text is not this small";
  EXPECT_TRUE(fs::exists(out() / "log.csv"));
  EXPECT_TRUE(fs::exists(out() / "log.gp"));
  EXPECT_TRUE(temporaries(out()).empty());
  const auto plots = summary_plots();
  ASSERT_EQ(plots.size(), 1u);
  EXPECT_EQ(plots[0], nlohmann::json({{"scope", "log"}, {"file", "log.png"}, {"script", "log.gp"}, {"rendered", true}}));
}

// Quotes (a title may start with one: gnuplot 5.4 misreads '''... in single quotes), a
// backquote command (gnuplot would run it inside double quotes), '@', '<' and '&' reach the SVG
// as plain text; the legend names the columns as the CSV's header does.
TEST_F(Plots, SvgIsXmlWithTheTitleTheAxesAndTheLegend) {
  SKIP_WITHOUT_GNUPLOT();
  const fs::path marker = dir_ / "backquote-ran";
  const std::string title = "'It's \"held\" `touch " + marker.string() + "` @x <&> \\";
  const auto d = diagram(R"([{"file": "plots/sine.svg", "title": )" + nlohmann::json(title).dump() +
                         R"J(, "ylabel": "angle (rad)", "xlabel": "t (s)"}])J");
  std::string said;
  ASSERT_EQ(run_cli("run " + d + out_arg() + " -q", &said), 0) << said;
  EXPECT_EQ(said, "");
  const std::string svg = slurp(out() / "plots" / "sine.svg");
  const Xml xml = parse_xml(svg);
  ASSERT_TRUE(xml.ok) << xml.error;
  EXPECT_EQ(xml.root, "svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_TRUE(has_text(xml, title)) << svg.substr(0, 2000);
  EXPECT_TRUE(has_text(xml, "motor_theta"));  // noenhanced: no subscript
  EXPECT_TRUE(has_text(xml, "load angle (rad)"));
  EXPECT_TRUE(has_text(xml, "angle (rad)"));
  EXPECT_TRUE(has_text(xml, "t (s)"));
  EXPECT_FALSE(fs::exists(marker)) << "a backquote in a title ran a command";
  EXPECT_TRUE(fs::exists(out() / "plots" / "sine.gp"));
  EXPECT_TRUE(temporaries(out()).empty());
}

// The script stands on its own: it reads the CSV by a relative path, so `gnuplot SCRIPT` in the
// output folder draws the image again; the time window is its xrange.
TEST_F(Plots, TheScriptHasTheWindowAndRedrawsTheImageInTheOutputFolder) {
  const auto d = diagram(R"J([{"file": "zoom/hold.svg", "from": 0.25, "to": 0.75, "signals": ["load angle (rad)"]},
                             {"file": "start.png", "to": 0.5}])J");
  std::string said;
  ASSERT_EQ(run_cli_with_path((dir_ / "empty-bin").string(), "run " + d + out_arg(), &said), 0) << said;
  const std::string gp = slurp(out() / "zoom" / "hold.gp");
  EXPECT_NE(gp.find("set xrange [0.25:0.75]\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set terminal svg size 1000,500 noenhanced"), std::string::npos) << gp;
  EXPECT_NE(gp.find("outfile = \"zoom/hold.svg\""), std::string::npos) << gp;
  EXPECT_NE(gp.find("set title \"log\"\n"), std::string::npos) << gp;  // the default: the scope id
  EXPECT_NE(gp.find("set xlabel \"time (s)\"\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set ylabel \"value\"\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set grid\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set key "), std::string::npos) << gp;
  // only the chosen signal (column 3 of t, motor_theta, load angle), titled by the header row
  EXPECT_NE(gp.find("plot \"log.csv\" using 1:3 with lines lw 1.5 title columnheader(3)\n"), std::string::npos) << gp;
  EXPECT_EQ(gp.find("using 1:2"), std::string::npos) << gp;
  const std::string start = slurp(out() / "start.gp");
  EXPECT_NE(start.find("set xrange [*:0.5]\n"), std::string::npos) << start;
  EXPECT_NE(start.find("set terminal pngcairo size 1000,500"), std::string::npos) << start;
  EXPECT_NE(start.find("using 1:2 with lines lw 1.5 title columnheader(2), \\\n"), std::string::npos) << start;
  EXPECT_NE(start.find("using 1:3 with lines lw 1.5 title columnheader(3)\n"), std::string::npos) << start;

  if (!gnuplot_installed()) GTEST_SKIP() << "gnuplot is not installed: the scripts are checked, not run";
  ASSERT_EQ(std::system(("cd '" + out().string() + "' && gnuplot zoom/hold.gp && gnuplot start.gp").c_str()), 0);
  const Xml xml = parse_xml(slurp(out() / "zoom" / "hold.svg"));
  ASSERT_TRUE(xml.ok) << xml.error;
  EXPECT_TRUE(has_text(xml, "load angle (rad)"));
  EXPECT_FALSE(has_text(xml, "motor_theta"));
  // The x axis spans the window: ticks 0.3 ... 0.7 (the y ticks, 4 ... 14, are whole numbers),
  // and none outside it.
  EXPECT_TRUE(has_text(xml, "0.3"));
  EXPECT_TRUE(has_text(xml, "0.7"));
  for (const auto& t : xml.texts)
    if (t.size() > 2 && t.compare(0, 2, "0.") == 0 && t.find_first_not_of("0123456789.") == std::string::npos) {
      EXPECT_GE(std::stod(t), 0.25) << t;
      EXPECT_LE(std::stod(t), 0.75) << t;
    }
  EXPECT_EQ(slurp(out() / "start.png").substr(1, 3), "PNG");
}

TEST_F(Plots, WithoutGnuplotTheRunSucceedsWritesTheScriptsAndSaysHowToGetTheImages) {
  const auto d = diagram(R"([{"file": "log.png"}, {"file": "more/zoom.svg", "from": 0.5}])");
  fs::create_directories(out());
  std::ofstream(out() / "log.png") << "an image of an earlier run";
  std::string said;
  ASSERT_EQ(run_cli_with_path((dir_ / "empty-bin").string(), "run " + d + out_arg(), &said), 0) << said;
  EXPECT_NE(said.find("plots_demo: 1000 steps"), std::string::npos) << said;
  EXPECT_NE(said.find("plots: gnuplot not found; install it with 'sudo apt-get install gnuplot-nox' (tools/run does) and run "
                      "'gnuplot log.gp', 'gnuplot more/zoom.gp' in " + out().string() + "\n"),
            std::string::npos)
      << said;
  EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 2) << said;  // the run's line and that one
  EXPECT_TRUE(fs::exists(out() / "log.csv"));
  EXPECT_TRUE(fs::exists(out() / "log.gp"));
  EXPECT_TRUE(fs::exists(out() / "more" / "zoom.gp"));
  EXPECT_FALSE(fs::exists(out() / "log.png")) << "an image that does not show this run's CSV was left";
  EXPECT_FALSE(fs::exists(out() / "more" / "zoom.svg"));
  EXPECT_TRUE(temporaries(out()).empty());
  const auto plots = summary_plots();
  ASSERT_EQ(plots.size(), 2u);
  EXPECT_EQ(plots[1], nlohmann::json({{"scope", "log"}, {"file", "more/zoom.svg"}, {"script", "more/zoom.gp"},
                                      {"rendered", false}, {"why", "gnuplot not found on PATH"}}));
}

// A gnuplot that fails (here a stand-in that writes half an image and exits 1): a warning
// naming the plot and what gnuplot said, exit 0, no image and no temporary file.
TEST_F(Plots, AFailingGnuplotIsAWarningNamingThePlotNotAFailedRun) {
  const fs::path bin = dir_ / "bad-bin";
  fs::create_directories(bin);
  std::ofstream(bin / "gnuplot") << "#!/bin/sh\n"
                                    "printf 'half an image' > \"$3\"\n"
                                    "echo '\"./log.gp\" line 14: all points y value undefined!' >&2\n"
                                    "exit 1\n";
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const auto d = diagram(R"([{"file": "log.png"}])");
  std::string said;
  ASSERT_EQ(run_cli_with_path(bin.string() + ":/usr/bin:/bin", "run " + d + out_arg() + " -q", &said), 0) << said;
  EXPECT_EQ(said,
            "plots: log.png (scope 'log', plots/0) not rendered: gnuplot exited with status 1: \"./log.gp\" line 14: all "
            "points y value undefined!\n");
  EXPECT_TRUE(fs::exists(out() / "log.csv"));
  EXPECT_TRUE(fs::exists(out() / "log.gp"));
  EXPECT_FALSE(fs::exists(out() / "log.png"));
  EXPECT_TRUE(temporaries(out()).empty());
  const auto plots = summary_plots();
  EXPECT_FALSE(plots[0]["rendered"].get<bool>());
  EXPECT_NE(plots[0]["why"].get<std::string>().find("all points y value undefined"), std::string::npos) << plots;
}

// SIGTERM while the plots are drawn (a stand-in gnuplot that waits): the run is complete and
// kept, exit 3, and summary.json's error has its id, as every other run error.
TEST_F(Plots, AnInterruptWhileDrawingKeepsTheRunAndSaysSoWithAnId) {
  const fs::path bin = dir_ / "slow-bin";
  fs::create_directories(bin);
  const fs::path started = dir_ / "gnuplot-started";
  std::ofstream(bin / "gnuplot") << "#!/bin/sh\ntouch '" << started.string() << "'\nexec sleep 60\n";
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const auto d = diagram(R"([{"file": "log.png"}])");
  std::string said;
  const std::string cmd = "PATH='" + bin.string() + ":/usr/bin:/bin'; " + std::string(BLOCKFLOW_CLI) + " run -q " + d + out_arg() +
                          " 2>&1 & pid=$!; i=0; while [ ! -e '" + started.string() +
                          "' ] && [ $i -lt 600 ]; do sleep 0.05; i=$((i+1)); done; kill -TERM $pid; wait $pid";
  EXPECT_EQ(run_shell(cmd, &said), 3) << said;
  EXPECT_NE(said.find("blockflow: interrupted while drawing the plots; the run is complete"), std::string::npos) << said;
  const auto summary = nlohmann::json::parse(slurp(out() / "summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>()) << summary;
  EXPECT_EQ(summary["error"], "error[run.interrupted] interrupted while drawing the plots; the run is complete") << summary;
  EXPECT_EQ(summary["plots"][0]["why"], "interrupted") << summary;
  EXPECT_TRUE(fs::exists(out() / "log.csv"));
  EXPECT_TRUE(temporaries(out()).empty());
}

// A window that starts after the end of the run (t_end 1 s; or a run shortened by --t-end) has
// no points to draw: a warning that says so, not gnuplot's complaint; the run succeeds.
TEST_F(Plots, AWindowAfterTheEndIsAWarning) {
  SKIP_WITHOUT_GNUPLOT();
  const auto d = diagram(R"([{"file": "late.png", "from": 5, "to": 6}, {"file": "ok.svg"}])");
  std::string said;
  ASSERT_EQ(run_cli("run " + d + out_arg() + " -q", &said), 0) << said;
  EXPECT_NE(said.find("plots: late.png (scope 'log', plots/0) not rendered: its window starts at 5 s, at or after t_end "
                      "(1 s): no rows to draw"),
            std::string::npos)
      << said;
  said.clear();
  ASSERT_EQ(run_cli("run " + d + out_arg() + " -q --t-end 0.5", &said), 0) << said;
  EXPECT_NE(said.find("not rendered: its window starts at 5 s, at or after t_end (0.5 s)"), std::string::npos) << said;
  ASSERT_EQ(run_cli("run " + d + out_arg() + " -q", &said), 0) << said;
  EXPECT_FALSE(fs::exists(out() / "late.png"));
  EXPECT_TRUE(fs::exists(out() / "ok.svg"));
  EXPECT_TRUE(temporaries(out()).empty());
  const auto plots = summary_plots();
  EXPECT_FALSE(plots[0]["rendered"].get<bool>());
  EXPECT_TRUE(plots[1]["rendered"].get<bool>());
}

TEST_F(Plots, NoPlotsWritesNoScriptAndNoImage) {
  const auto d = diagram(R"([{"file": "log.png"}])");
  std::string said;
  ASSERT_EQ(run_cli("run " + d + out_arg() + " --no-plots", &said), 0) << said;
  EXPECT_EQ(said.find("plots:"), std::string::npos) << said;
  EXPECT_TRUE(fs::exists(out() / "log.csv"));
  EXPECT_FALSE(fs::exists(out() / "log.gp"));
  EXPECT_FALSE(fs::exists(out() / "log.png"));
  EXPECT_EQ(summary_plots(), nlohmann::json::parse(R"([{"scope": "log", "file": "log.png", "rendered": false, "why": "--no-plots"}])"));
}

TEST_F(Plots, ADiagramWithoutPlotsHasAnEmptyList) {
  const auto d = write("plain.json", R"({"blockflow": 1, "simulation": {"t_end": 1},
    "blocks": [{"id": "c", "type": "constant"}, {"id": "log", "type": "scope"}], "connections": [{"from": "c.y", "to": "log.u1"}]})");
  ASSERT_EQ(run_cli("run " + d + out_arg() + " -q"), 0);
  EXPECT_EQ(summary_plots(), nlohmann::json::array());
}

// A run that stops early keeps its rows; the scripts are written (to plot them by hand), the
// images are not drawn.
TEST_F(Plots, AnIncompleteRunWritesTheScriptsAndDrawsNothing) {
  const auto d = write("nan.json", R"({"blockflow": 1, "name": "nan", "simulation": {"t_end": 1.0},
    "blocks": [{"id": "t", "type": "clock"}, {"id": "half", "type": "constant", "params": {"value": 0.5}},
               {"id": "shift", "type": "sum", "params": {"signs": "+-"}},
               {"id": "hold", "type": "zero_order_hold", "params": {"period": 0.1}},
               {"id": "inv", "type": "product", "params": {"ops": "/"}},
               {"id": "log", "type": "scope", "params": {"period": 0.1, "plots": [{"file": "log.png"}]}}],
    "connections": [{"from": "t.y", "to": "shift.u1"}, {"from": "half.y", "to": "shift.u2"},
                    {"from": "shift.y", "to": "hold.u"}, {"from": "hold.y", "to": "inv.u1"}, {"from": "inv.y", "to": "log.u1"}]})");
  std::string said;
  ASSERT_EQ(run_cli("run " + d + out_arg(), &said), 3) << said;
  EXPECT_EQ(said.find("plots:"), std::string::npos) << said;
  EXPECT_TRUE(fs::exists(out() / "log.gp"));
  EXPECT_FALSE(fs::exists(out() / "log.png"));
  const auto plots = summary_plots();
  EXPECT_EQ(plots[0]["why"], "the run did not complete");
}

TEST_F(Plots, TwoScopesWritingOneFileAreRefusedBeforeTheRun) {
  const auto d = write("two.json", R"({"blockflow": 1, "simulation": {"t_end": 1},
    "blocks": [{"id": "c", "type": "constant"},
               {"id": "a", "type": "scope", "params": {"plots": [{"file": "p/x.png"}]}},
               {"id": "b", "type": "scope", "params": {"plots": [{"file": "q.png"}, {"file": "p/x.png"}]}},
               {"id": "e", "type": "scope", "params": {"plots": [{"file": "p/x.svg"}]}}],
    "connections": [{"from": "c.y", "to": "a.u1"}, {"from": "c.y", "to": "b.u1"}, {"from": "c.y", "to": "e.u1"}]})");
  std::string said;
  EXPECT_EQ(run_cli("validate " + d, &said), 2);
  EXPECT_NE(said.find("error[param.value] /blocks/2/params/plots/1/file: block 'b' (scope) parameter 'plots/1/file': expected "
                      "a file no other scope's plot writes, got 'p/x.png'; the image 'p/x.png' is also written by scope 'a' "
                      "(plots/0) (line 4)"),
            std::string::npos)
      << said;
  EXPECT_NE(said.find("error[param.value] /blocks/3/params/plots/0/file: block 'e' (scope) parameter 'plots/0/file': expected "
                      "a file no other scope's plot writes, got 'p/x.svg'; the script 'p/x.gp' is also written by scope 'a'"),
            std::string::npos)
      << said;
  EXPECT_EQ(run_cli("run " + d + out_arg(), &said), 2);
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(Plots, ABadPlotIsRefusedWithItsPointerAndNothingIsWritten) {
  const auto d = diagram(R"([{"file": "log.png"}, {"file": "zoom.png", "from": 0.8, "to": 0.2}])");
  std::string said;
  EXPECT_EQ(run_cli("run " + d + out_arg(), &said), 2);
  EXPECT_NE(said.find("error[param.value] /blocks/2/params/plots/1/to: block 'log' (scope) parameter 'plots/1/to': expected "
                      "to > from (0.8 s), got 0.2 s (line 6)"),
            std::string::npos)
      << said;
  EXPECT_FALSE(fs::exists(out()));
  // The line is that of the key, also when the plot spans several lines (it was the plots').
  const auto spread = diagram("[{\"file\": \"zoom.png\",\n\"from\": 0.8,\n\"to\": 0.2}]");
  EXPECT_EQ(run_cli("validate " + spread, &said), 2);
  EXPECT_NE(said.find("/blocks/2/params/plots/0/to: block 'log' (scope) parameter 'plots/0/to': expected to > from "
                      "(0.8 s), got 0.2 s (line 8)"),
            std::string::npos)
      << said;
  const auto bad_from = diagram(R"([{"file": "log.png", "from": "0.8"}])");
  EXPECT_EQ(run_cli("validate " + bad_from, &said), 2);
  EXPECT_NE(said.find("error[param.type] /blocks/2/params/plots/0/from: block 'log' (scope) parameter 'plots/0/from': "
                      "expected a time in seconds (a number), got string \"0.8\""),
            std::string::npos)
      << said;
}

}  // namespace
}  // namespace blockflow::testing
