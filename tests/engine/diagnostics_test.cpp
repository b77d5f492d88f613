// Rejected diagrams: the error id, the JSON pointer and the full message text are pinned, so
// that they stay useful to the person reading them.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "support/test_util.h"

namespace blockflow::testing {
namespace {

// A small valid frame around the blocks and connections under test.
std::string diagram(const std::string& blocks, const std::string& connections, const std::string& extra = "") {
  return R"({"blockflow": 1, "name": "t", )" + extra + R"("simulation": {"t_end": 1.0},
  "blocks": )" + blocks + R"(,
  "connections": )" + connections + "}";
}

std::string only(const std::string& text) {
  auto d = rejection(text);
  EXPECT_EQ(d.size(), 1u);
  std::string all;
  for (const auto& x : d) all += x.format() + "\n";
  return all.empty() ? "" : all.substr(0, all.size() - 1);
}

TEST(Diagnostics, MalformedJson) {
  EXPECT_EQ(only("{\"blockflow\": 1,\n \"blocks\": [ }"),
            "error[json.parse] (diagram): test.json is not valid JSON: column 14: syntax error while parsing value - "
            "unexpected '}'; expected '[', '{', or a literal (line 2)");
}

TEST(Diagnostics, GarbageBytesAreShownEscaped) {
  EXPECT_EQ(only("\xff\xfe\x01"),
            "error[json.parse] (diagram): test.json is not valid JSON: column 1: syntax error while parsing value - "
            "invalid literal; last read: '\\xff' (line 1)");
}

// A diagram saved as UTF-16 (with or without its byte-order mark) is named as such; a NUL
// elsewhere is just not text.
TEST(Diagnostics, Utf16IsNamed) {
  const std::string utf16le("\xff\xfe{\0\n\0}\0", 8), bare("{\0}\0", 4), late("{\"a\": 1}\0", 9);
  EXPECT_NE(only(utf16le).find("a NUL byte (\\x00) at byte 4; the file looks like UTF-16 or UTF-32: save it as UTF-8"), std::string::npos)
      << only(utf16le);
  EXPECT_NE(only(bare).find("at byte 2; the file looks like UTF-16"), std::string::npos) << only(bare);
  EXPECT_NE(only(late).find("at byte 9; a diagram is text"), std::string::npos) << only(late);
}

// A number too large for a double: the parser's exception has no position; the line is found
// from the number's text.
TEST(Diagnostics, NumberOverflowNamesItsLine) {
  EXPECT_EQ(only("{\"blockflow\": 1,\n \"name\": \"x\",\n \"simulation\": {\"t_end\": 1e400}}"),
            "error[json.parse] (diagram): test.json is not usable JSON: number overflow parsing '1e400' (the largest "
            "number is about 1.8e308) (line 3)");
}

// A base tick too fine names the block that declares the period setting it, not a block listed
// before it that only inherits that rate (the gain here), in both places it can be refused: a
// period too many ticks long (the builder), t_end too many ticks long (the simulator).
TEST(Diagnostics, ABaseTickTooFineNamesTheBlockThatSetsIt) {
  const auto with = [](const char* hold_period, const char* scope) {
    return std::string(R"({"blockflow": 1, "simulation": {"t_end": 1},
      "blocks": [{"id": "c", "type": "constant"}, {"id": "g", "type": "gain"},
                 {"id": "h", "type": "zero_order_hold", "params": {"period": )") +
           hold_period + R"(}}, {"id": "s", "type": "scope")" + scope + R"(}],
      "connections": [{"from": "c.y", "to": "h.u"}, {"from": "h.y", "to": "g.u"}, {"from": "g.y", "to": "s.u1"}]})";
  };
  const std::string builder = only(with("1e-300", R"(, "params": {"period": 0.1})"));
  // The hold's 1e-300 s is further from 1 s than the scope's 0.1 s: the message is at the hold.
  EXPECT_NE(builder.find("error[sample_time.invalid] /blocks/2/params/period: block 'h' (zero_order_hold)'s period, 1e-300 s, makes the "
                         "base tick of 1e-300 s: block 's' (scope)'s period 0.1 s is 1e+299 ticks of it"),
            std::string::npos)
      << builder;
  const std::string simulator = only(with("5e-324", ""));
  EXPECT_NE(simulator.find("error[sim.value] /simulation/t_end: t_end / base tick"), std::string::npos) << simulator;
  EXPECT_NE(simulator.find("from block 'h' (zero_order_hold)'s period"), std::string::npos) << simulator;
}

TEST(Diagnostics, UnknownType) {
  EXPECT_EQ(only(diagram(R"([{"id": "g", "type": "xyzzy"}])", "[]")),
            "error[block.unknown_type] /blocks/0/type: block 'g' has unknown type 'xyzzy' (`blockflow blocks` lists "
            "the types; a plugin's types need the plugin loaded: the diagram's \"plugins\" or --plugin) (line 2)");
}

// A misspelt name gets the nearest known one: a changed, missing or extra letter, two letters
// swapped, or another case.
TEST(Diagnostics, MisspeltTypesParametersAndPortsGetTheNearestName) {
  const auto type_hint = [](const std::string& type) {
    const std::string m = only(diagram(R"([{"id": "g", "type": ")" + type + R"("}])", "[]"));
    const auto at = m.find("did you mean '");
    return at == std::string::npos ? m : m.substr(at + 14, m.find('\'', at + 14) - at - 14);
  };
  EXPECT_EQ(type_hint("gian"), "gain");                      // swapped
  EXPECT_EQ(type_hint("dc_moter"), "dc_motor");              // changed
  EXPECT_EQ(type_hint("intgrator"), "integrator");           // missing
  EXPECT_EQ(type_hint("unit_dealy"), "unit_delay");          // swapped
  EXPECT_EQ(type_hint("zero_order_hld"), "zero_order_hold");  // missing
  EXPECT_EQ(type_hint("Sine"), "sine");                      // case
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant", "params": {"valeu": 2}}])", "[]")),
            "error[param.unknown] /blocks/0/params/valeu: block 'c' (constant) has no parameter 'valeu' (did you "
            "mean 'value'?); known: value (line 2)");
  const auto wired = [](const std::string& from, const std::string& to) {
    return only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "g", "type": "gain"}])",
                        R"([{"from": ")" + from + R"(", "to": ")" + to + R"("}])"));
  };
  const std::string out = wired("c.Y", "g.u");
  EXPECT_NE(out.find("block 'c' (constant) has no output 'Y' (did you mean 'y'?); outputs: y"), std::string::npos) << out;
  const std::string in = wired("c.y", "g.inp");
  EXPECT_NE(in.find("block 'g' (gain) has no input 'inp'; inputs: u"), std::string::npos) << in;  // nothing near
}

// A connection that cannot be read is one mistake: its target's input is not also reported as
// unconnected (the scope below counts one input, u1, which that connection was meant to feed).
TEST(Diagnostics, AMisspeltConnectionIsOneError) {
  const std::string blocks = R"([{"id": "c", "type": "constant"}, {"id": "l", "type": "scope"}])";
  EXPECT_EQ(only(diagram(blocks, R"([{"from": "c", "to": "l.u-1"}])")),
            "error[connect.syntax] /connections/0/to: expected \"block.port\" (or \"block\" for a block with one "
            "port), got \"l.u-1\" (line 3)");
  EXPECT_EQ(only(diagram(blocks, R"([{"from": "c.y+", "to": "l.u1"}])")),
            "error[connect.syntax] /connections/0/from: expected \"block.port\" (or \"block\" for a block with one "
            "port), got \"c.y+\" (line 3)");
  // Simulink's numbering, "l.2": told that ports have names.
  EXPECT_EQ(only(diagram(blocks, R"([{"from": "c", "to": "l.2"}])")),
            "error[connect.syntax] /connections/0/to: expected \"block.port\" (or \"block\" for a block with one "
            "port), got \"l.2\"; ports are named, not numbered: write the port's name (a sum's second input is u2, a "
            "demux's first output y1; `blockflow blocks TYPE` lists a type's ports) (line 3)");
}

// Simulink's ways of writing a sample time get a word on what to write instead.
TEST(Diagnostics, SimulinkSampleTimesAreExplained) {
  const auto hold = [](const std::string& period) {
    return diagram(R"([{"id": "c", "type": "constant"}, {"id": "h", "type": "zero_order_hold", "params": {"period": )" + period +
                       R"(}}, {"id": "l", "type": "scope"}])",
                   R"([{"from": "c", "to": "h.u"}, {"from": "h", "to": "l.u1"}])");
  };
  EXPECT_EQ(only(hold("-1")),
            "error[param.type] /blocks/1/params/period: block 'h' (zero_order_hold) parameter 'period' [s]: expected number "
            "> 0, got number -1; there is no inherited period (Simulink's -1): give the block its own period (line 2)");
  EXPECT_EQ(only(hold("[0.05, 0.02]")),
            "error[param.type] /blocks/1/params/period: block 'h' (zero_order_hold) parameter 'period' [s]: expected number "
            "> 0, got array of 2 elements; for Simulink's [period, offset] give the two as \"period\" and \"offset\" (line 2)");
  EXPECT_EQ(only(hold("-2")).find("inherited"), std::string::npos);  // only -1 is Simulink's
}

// MATLAB's solver names point at the same method here.
TEST(Diagnostics, MatlabSolverNamesPointAtTheSameMethod) {
  const auto with = [](const std::string& solver) {
    return only(R"({"blockflow": 1, "simulation": {"t_end": 1, "solver": ")" + solver + R"("},
      "blocks": [{"id": "c", "type": "constant"}]})");
  };
  EXPECT_EQ(with("ode45"), "error[sim.solver] /simulation/solver: expected one of: euler, rk4, dopri45, got \"ode45\"; "
                           "ode45's method, Dormand-Prince 5(4), is 'dopri45' here (line 1)");
  EXPECT_NE(with("rk45").find("rk45's method, Dormand-Prince 5(4), is 'dopri45' here"), std::string::npos);
  EXPECT_NE(with("ode4").find("ode4's method, the classical Runge-Kutta, is 'rk4' here"), std::string::npos);
  EXPECT_NE(with("ode1").find("ode1's method, forward Euler, is 'euler' here"), std::string::npos);
  EXPECT_NE(with("rk5").find("did you mean 'rk4'?"), std::string::npos) << with("rk5");  // the spelling hint stays
}

// A bad parameter and a connection from that block to a block that does not exist are two
// mistakes, and both are listed (the connection used to be skipped whole with its block).
TEST(Diagnostics, AConnectionFromABrokenBlockStillHasItsOtherEndChecked) {
  const auto d = rejection(diagram(R"([{"id": "src", "type": "sine", "params": {"amplitude": "x"}}])",
                                   R"([{"from": "src.y", "to": "log.u1"}])"));
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].id, "param.type");
  EXPECT_EQ(d[0].pointer, "/blocks/0/params/amplitude");
  EXPECT_EQ(d[1].id, "connect.unknown_block");
  EXPECT_EQ(d[1].pointer, "/connections/0/to");
}

// Short words get no far-fetched suggestion: 'x' is one edit from gain's 'k' and 'Rate' two from
// 'Ra', neither is meant; a misspelt block id in a connection gets the nearest id.
TEST(Diagnostics, SuggestionsAreNotFarFetched) {
  const std::string x = only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "g", "type": "gain", "params": {"x": 1}}])",
                                     R"([{"from": "c.y", "to": "g.u"}])"));
  EXPECT_EQ(x.find("did you mean"), std::string::npos) << x;
  const std::string rate = only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "m", "type": "dc_motor", "params": {"Rate": 1}}])",
                                        R"([{"from": "c.y", "to": "m.voltage"}])"));
  EXPECT_EQ(rate.find("did you mean"), std::string::npos) << rate;
  const std::string id = only(diagram(R"([{"id": "motor", "type": "constant"}, {"id": "g", "type": "gain"}])",
                                      R"([{"from": "motr.y", "to": "g.u"}])"));
  EXPECT_NE(id.find("no block 'motr' in the diagram (\"motr.y\"); similar: motor"), std::string::npos) << id;
}

// An abbreviated or cut-off name gets the one name it starts like: "transfer_fcn" (Simulink's
// name) is transfer_function, "integ" integrator, "unit_del" unit_delay.
TEST(Diagnostics, AnAbbreviatedTypeGetsTheNameItStartsLike) {
  const std::string fcn = only(diagram(R"([{"id": "p", "type": "transfer_fcn"}])", "[]"));
  EXPECT_NE(fcn.find("block 'p' has unknown type 'transfer_fcn'; did you mean 'transfer_function'?"), std::string::npos) << fcn;
  const std::string integ = only(diagram(R"([{"id": "p", "type": "integ"}])", "[]"));
  EXPECT_NE(integ.find("did you mean 'integrator'?"), std::string::npos) << integ;
  const std::string unit = only(diagram(R"([{"id": "p", "type": "unit_del"}])", "[]"));
  EXPECT_NE(unit.find("did you mean 'unit_delay'?"), std::string::npos) << unit;
}

// A name of a million characters among the known ones (a diagram parameter) costs no more than
// its length: the misspelt reference is compared in rolling rows, and names whose length alone
// rules them out are skipped (a full table was 1.6 GB here).
TEST(Diagnostics, AHugeNameDoesNotMakeTheSuggestionExpensive) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "a limit on virtual memory does not work with the sanitizers' shadow memory";
#else
  const std::string dir = ::testing::TempDir();
  const std::string file = dir + "/huge_name.json";
  {
    std::ofstream out(file);
    out << R"({"blockflow": 1, "parameters": {")" << std::string(1000000, 'b') << R"(": 1}, "simulation": {"t_end": 1},
      "blocks": [{"id": "c", "type": "constant", "params": {"value": "$)" << std::string(199, 'b') << R"("}},
                 {"id": "s", "type": "scope"}], "connections": [{"from": "c", "to": "s"}]})";
  }
  std::string out;
  EXPECT_EQ(run_shell("ulimit -v 600000; " + std::string(BLOCKFLOW_CLI) + " validate " + file + " 2>&1", &out), 2) << out;
  EXPECT_NE(out.find("refers to diagram parameter '" + std::string(199, 'b') + "', which is not defined"), std::string::npos)
      << out.substr(0, 300);
  std::remove(file.c_str());
#endif
}

TEST(Diagnostics, UnknownParameterListsTheKnownOnes) {
  EXPECT_EQ(only(diagram(R"([{"id": "g", "type": "saturation", "params": {"lower": -1, "uper": 2}},
                             {"id": "c", "type": "constant"}])",
                         R"([{"from": "c.y", "to": "g.u"}])")),
            "error[param.unknown] /blocks/0/params/uper: block 'g' (saturation) has no parameter 'uper' (did you mean 'upper'?); known: "
            "lower, upper (line 2)");
}

TEST(Diagnostics, BadParameterValue) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant"},
                             {"id": "hold", "type": "zero_order_hold", "params": {"period": 0}}])",
                         R"([{"from": "c.y", "to": "hold.u"}])")),
            "error[param.type] /blocks/1/params/period: block 'hold' (zero_order_hold) parameter 'period' [s]: "
            "expected number > 0, got number 0 (line 3)");
}

TEST(Diagnostics, NaNWrittenAsAStringIsNotANumber) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant"},
                             {"id": "k", "type": "gain", "params": {"k": "NaN"}}])",
                         R"([{"from": "c.y", "to": "k.u"}])")),
            "error[param.type] /blocks/1/params/k: block 'k' (gain) parameter 'k': expected matrix (number, array of "
            "numbers, or array of rows), got string \"NaN\" (line 3)");
}

TEST(Diagnostics, DuplicateId) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "c", "type": "constant"}])", "[]")),
            "error[block.duplicate_id] /blocks/1/id: block 'c' (constant): this id is already used by /blocks/0 (line 2)");
}

// A message about a block's own fields names the block, as the builder's messages do.
TEST(Diagnostics, AMessageAboutABlocksFieldsNamesTheBlock) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant", "params": null}])", "[]")),
            "error[diagram.type] /blocks/0/params: block 'c' (constant): expected an object of name: value, got null (line 2)");
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": ["constant"]}])", "[]")),
            "error[diagram.type] /blocks/0/type: block 'c': expected a string, got array (line 2)");
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant", "param": {}}])", "[]")),
            "error[diagram.unknown_key] /blocks/0/param: block 'c' (constant): unknown key \"param\" in a block; did you "
            "mean 'params'? (allowed: id, type, params, description, ui) (line 2)");
}

TEST(Diagnostics, MissingDollarParameter) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant", "params": {"value": "$V0"}}])", "[]",
                         R"("parameters": {"V": 1}, )")),
            "error[param.unresolved] /blocks/0/params/value: block 'c' (constant): \"$V0\" refers to diagram parameter 'V0', which is not "
            "defined; did you mean 'V'? (defined: V) (line 2)");
}

TEST(Diagnostics, UnknownPortNamesTheAvailableOnes) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "k", "type": "gain"}])",
                         R"([{"from": "c.y", "to": "k.in"}])")),
            "error[connect.unknown_port] /connections/0/to: block 'k' (gain) has no input 'in'; inputs: u (line 3)");
}

// A scope with two labels, fed through u1 and a misnamed u0: the connection is the mistake (a
// scope's inputs are u1, u2, ...), not the labels' count, which u0 makes look one too many.
TEST(Diagnostics, AMisnamedScopeInputIsReportedAtItsConnectionNotAsTheLabelsCount) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "log", "type": "scope", "params": {"labels": ["a", "b"]}}])",
                         R"([{"from": "c.y", "to": "log.u1"}, {"from": "c.y", "to": "log.u0"}])")),
            "error[connect.unknown_port] /connections/1/to: block 'log' (scope) has no input 'u0' (did you mean 'u1'?); "
            "inputs: u1 (line 3)");
  // Well-named inputs that do not match the labels are the labels' mistake, as before.
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "log", "type": "scope", "params": {"labels": ["a", "b"]}}])",
                         R"([{"from": "c.y", "to": "log.u1"}])")),
            "error[param.value] /blocks/1/params/labels: block 'log' (scope) parameter 'labels': expected one label per "
            "input (1), got 2 (line 2)");
}

// Which block a sample-time error points at: a period many decades further from 1 s than the
// others is the likely mistake — the tiny one that makes a tick too fine for a slow block to
// count (1e-300 next to 0.01), a subnormal among ordinary periods — and a period far slower
// than the rest (1e17 s) is pointed at itself.
TEST(Diagnostics, ASampleTimeErrorPointsAtThePeriodOutOfRange) {
  const auto first_error = [](const std::vector<std::string>& periods) {
    std::string blocks = "[";
    for (std::size_t i = 0; i < periods.size(); ++i)
      blocks += std::string(i ? ", " : "") + R"({"id": "s)" + std::to_string(i) + R"(", "type": "sine", "params": {"period": )" +
                periods[i] + "}}";
    const auto d = rejection(diagram(blocks + "]", "[]"));
    return d.empty() ? std::string("accepted") : d[0].id + " " + d[0].pointer;
  };
  EXPECT_EQ(first_error({"0.01", "1e-300"}), "sample_time.invalid /blocks/1/params/period");
  EXPECT_EQ(first_error({"0.01", "0.02", "5e-324"}), "sample_time.incommensurate /blocks/2/params/period");
  EXPECT_EQ(first_error({"1e17", "0.01"}), "sample_time.invalid /blocks/0/params/period");
  EXPECT_EQ(first_error({"0.1", "0.0333333333"}), "sample_time.incommensurate /blocks/0/params/period");  // no outlier: as before
  EXPECT_EQ(first_error({"1e-5", "0.0333333333"}), "sample_time.incommensurate /blocks/1/params/period");  // 10 µs is an ordinary period
}

// u3 on a sum of two signs is not a misspelt u1: the message says how many inputs it has.
TEST(Diagnostics, ANumberedInputBeyondTheBlocksSaysHowManyItHas) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "s", "type": "sum", "params": {"signs": "+-"}}])",
                         R"([{"from": "c.y", "to": "s.u1"}, {"from": "c.y", "to": "s.u2"}, {"from": "c.y", "to": "s.u3"}])")),
            "error[connect.unknown_port] /connections/2/to: block 's' (sum) has no input 'u3'; it has 2 numbered inputs, "
            "as its parameters set; inputs: u1, u2 (line 3)");
}

TEST(Diagnostics, ConnectionFromAnInputSaysSo) {
  auto d = rejection(diagram(R"([{"id": "c", "type": "constant"}, {"id": "k", "type": "gain"}, {"id": "k2", "type": "gain"}])",
                             R"([{"from": "c.y", "to": "k.u"}, {"from": "k.u", "to": "k2.u"}])"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].format(),
            "error[connect.unknown_port] /connections/1/from: block 'k' (gain) has no output 'u'; 'u' is an input, "
            "connections go from an output; outputs: y (line 3)");
}

TEST(Diagnostics, WidthMismatchNamesBothEndsAndBothWidths) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant", "params": {"value": [1, 2, 3]}},
                             {"id": "m", "type": "gain", "params": {"k": [[1, 0], [0, 1]]}}])",
                         R"([{"from": "c.y", "to": "m.u"}])")),
            "error[connect.width] /connections/0: c.y (width 3) -> m.u (width 2): widths must match; block 'm' (gain) "
            "expects width 2 at u, from its parameters or its type (`blockflow blocks gain` says which) (line 4)");
}

// A mismatch upstream is reported with the failure it causes downstream: the 3-wide mux into a
// 2 x 2 gain, whose 2 then fail a demux that needs 3.
TEST(Diagnostics, AWidthMismatchUpstreamIsReportedWithTheBlockItMadeFail) {
  const auto d = rejection(diagram(R"([{"id": "c1", "type": "constant"}, {"id": "c2", "type": "constant", "params": {"value": [2, 3]}},
                             {"id": "m", "type": "mux"}, {"id": "K", "type": "gain", "params": {"k": [[1, 0], [0, 1]]}},
                             {"id": "d", "type": "demux", "params": {"widths": [1, 2]}},
                             {"id": "log", "type": "scope"}])",
                                   R"([{"from": "c1", "to": "m.u1"}, {"from": "c2", "to": "m.u2"}, {"from": "m", "to": "K"},
                             {"from": "K", "to": "d"}, {"from": "d.y1", "to": "log.u1"}, {"from": "d.y2", "to": "log.u2"}])"));
  std::string all;
  for (const auto& x : d) all += x.format() + "\n";
  ASSERT_EQ(d.size(), 2u) << all;
  EXPECT_NE(all.find("error[connect.width] /connections/2: m.y (width 3) -> K.u (width 2): widths must match"), std::string::npos)
      << all;
  EXPECT_NE(all.find("error[block.invalid] /blocks/4: block 'd' (demux): input u has width 2; expected 3"), std::string::npos)
      << all;
}

TEST(Diagnostics, AlgebraicLoopListsTheWholeCycle) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "s", "type": "sum", "params": {"signs": "+-"}},
                             {"id": "k", "type": "gain", "params": {"k": 2}}])",
                         R"([{"from": "c.y", "to": "s.u1"}, {"from": "s.y", "to": "k.u"}, {"from": "k.y", "to": "s.u2"}])")),
            "error[algebraic_loop] /connections/1: algebraic loop: s.y -> k.u -> k.y -> s.u2 -> s.y; every block on "
            "it needs that input to compute its outputs (direct feedthrough). Break it with a block whose outputs "
            "come from its state: a unit_delay, an integrator, a strictly proper transfer_function or state_space; "
            "or, in your own block, declare that the input feeds none of its outputs directly "
            "(set_no_direct_feedthrough or set_direct_feedthrough) (line 4)");
}

TEST(Diagnostics, AlgebraicLoopThroughSeveralBlocks) {
  auto d = rejection(diagram(R"([{"id": "a", "type": "gain"}, {"id": "b", "type": "saturation"}, {"id": "c", "type": "gain"}])",
                             R"([{"from": "a.y", "to": "b.u"}, {"from": "b.y", "to": "c.u"}, {"from": "c.y", "to": "a.u"}])"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].id, "algebraic_loop");
  EXPECT_NE(d[0].message.find("a.y -> b.u -> b.y -> c.u -> c.y -> a.u -> a.y"), std::string::npos) << d[0].message;
}

TEST(Diagnostics, SelfConnectionIsALoop) {
  auto d = rejection(diagram(R"([{"id": "k", "type": "gain"}])", R"([{"from": "k.y", "to": "k.u"}])"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].message.find("algebraic loop: k.y -> k.u -> k.y"), std::string::npos) << d[0].message;
}

TEST(Diagnostics, LoopBrokenByAUnitDelayIsFine) {
  EXPECT_NO_THROW(build_json(diagram(R"([{"id": "k", "type": "gain"}, {"id": "z", "type": "unit_delay", "params": {"period": 0.1}}])",
                                     R"([{"from": "k.y", "to": "z.u"}, {"from": "z.y", "to": "k.u"}])")));
}

TEST(Diagnostics, UnconnectedInput) {
  EXPECT_EQ(only(diagram(R"([{"id": "k", "type": "gain"}])", "[]")),
            "error[connect.unconnected] /blocks/0: input k.u of block 'k' (gain) is not connected; every input needs "
            "a source (use a constant block for a fixed value) (line 2)");
}

TEST(Diagnostics, TwoSourcesForOneInput) {
  EXPECT_EQ(only(diagram(R"([{"id": "a", "type": "constant"}, {"id": "b", "type": "constant"}, {"id": "k", "type": "gain"}])",
                         R"([{"from": "a.y", "to": "k.u"}, {"from": "b.y", "to": "k.u"}])")),
            "error[connect.multiple_sources] /connections/1/to: input k.u already has a source (/connections/0); an "
            "input takes exactly one signal: add a sum or a mux to combine them (line 3)");
}

TEST(Diagnostics, UnknownKeyIsATypoNotSilence) {
  auto d = rejection(R"({"blockflow": 1, "simulaton": {"t_end": 1}, "simulation": {"t_end": 1},
                         "blocks": [{"id": "c", "type": "constant", "parms": {}}], "ui": {"anything": 1}})");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].id, "diagram.unknown_key");
  EXPECT_EQ(d[0].pointer, "/simulaton");
  EXPECT_NE(d[0].message.find("did you mean 'simulation'?"), std::string::npos) << d[0].message;
  EXPECT_EQ(d[1].pointer, "/blocks/0/parms");
}

TEST(Diagnostics, FutureFormatVersion) {
  EXPECT_EQ(only(R"({"blockflow": 2, "simulation": {"t_end": 1}, "blocks": []})"),
            "error[diagram.version] /blockflow: this file is written for diagram format 2; this blockflow reads format 1 (line 1)");
}

TEST(Diagnostics, EveryProblemIsReportedNotOnlyTheFirst) {
  auto d = rejection(diagram(R"([{"id": "a", "type": "sine", "params": {"freq": 1}}, {"id": "b", "type": "nope"},
                                 {"id": "k", "type": "gain"}, {"id": "z", "type": "unit_delay", "params": {"period": -1}}])",
                             R"([{"from": "k.y", "to": "z.u"}, {"from": "z.y", "to": "k.x"}])"));
  std::vector<std::string> ids;
  for (const auto& x : d) ids.push_back(x.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"param.unknown", "block.unknown_type", "param.type"})) << ::testing::PrintToString(ids);
}

TEST(Diagnostics, TEndMustBePositive) {
  EXPECT_EQ(only(R"({"blockflow": 1, "simulation": {"t_end": 0}, "blocks": [{"id": "c", "type": "constant"}]})"),
            "error[sim.value] /simulation/t_end: expected a number > 0 (s), got 0 (line 1)");
}

TEST(Diagnostics, EmptyDiagram) {
  EXPECT_EQ(only(R"({"blockflow": 1, "simulation": {"t_end": 1}, "blocks": []})"),
            "error[diagram.empty] /blocks: the diagram has no blocks (line 1)");
}

}  // namespace
}  // namespace blockflow::testing

namespace blockflow::testing {
namespace {
// An enormous count is refused before anything that size is allocated.
TEST(Diagnostics, TooManyPortsFromASignsString) {
  auto d = rejection(R"({"blockflow": 1, "simulation": {"t_end": 1},
    "blocks": [{"id": "s", "type": "sum", "params": {"signs": ")" + std::string(10001, '+') + R"("}}]})");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].id, "block.too_many_ports");
  EXPECT_EQ(d[0].pointer, "/blocks/0");
}

TEST(Diagnostics, EnormousPortCountIsRefused) {
  auto d = rejection(R"({"blockflow": 1, "simulation": {"t_end": 1},
    "blocks": [{"id": "log", "type": "scope", "params": {"inputs": 2000000000}}]})");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].format(), "error[param.type] /blocks/0/params/inputs: block 'log' (scope) parameter 'inputs': expected integer in [1, 10000], got number 2000000000 (line 2)");
}
}  // namespace
}  // namespace blockflow::testing

namespace blockflow::testing {
namespace {

// A message may quote a file's bytes (a parse error's "last read: ..."): what reaches the
// terminal is text, with well-formed UTF-8 kept and everything else as \xNN.
TEST(Diagnostics, FormatEscapesBytesThatAreNotText) {
  EXPECT_EQ(printable_text("plain ascii"), "plain ascii");
  EXPECT_EQ(printable_text("J \xe2\x8a\x99 X, \xc3\xa9"), "J \xe2\x8a\x99 X, \xc3\xa9");  // ⊙, é kept
  EXPECT_EQ(printable_text(std::string("a\x89PNG\r\n\x1a\0b", 10)), "a\\x89PNG\\x0d\\x0a\\x1a\\x00b");
  EXPECT_EQ(printable_text("\xc0\xaf"), "\\xc0\\xaf");          // overlong '/'
  EXPECT_EQ(printable_text("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(printable_text("\xe2\x8a"), "\\xe2\\x8a");          // cut short
  Diagnostic d{"json.parse", "/a\x01", "bad \xff byte", 3};
  EXPECT_EQ(d.format(), "error[json.parse] /a\\x01: bad \\xff byte (line 3)");
}

// The pointer names the parameter the message is about: another block's offset quoted as the
// base tick's source does not make a message about this block's period point at its offset,
// and a tick made by an offset points at that offset.
TEST(Diagnostics, ASampleTimeErrorPointsAtTheParameterItIsAbout) {
  const auto first = [](const std::string& a, const std::string& b) {
    const auto d = rejection(diagram(R"([{"id": "c", "type": "constant"},
                                         {"id": "a", "type": "zero_order_hold", "params": {)" + a + R"(}},
                                         {"id": "b", "type": "zero_order_hold", "params": {)" + b + "}}]",
                                     R"([{"from": "c.y", "to": "a.u"}, {"from": "c.y", "to": "b.u"}])"));
    return d.empty() ? std::string("accepted") : d[0].id + " " + d[0].pointer;
  };
  // b's period is 1e17 ticks of a's offset 1e-12 s: the message is about b's period.
  EXPECT_EQ(first(R"("period": 1, "offset": 1e-12)", R"("period": 1e5, "offset": 0.5)"),
            "sample_time.invalid /blocks/2/params/period");
  // a's offset 1e-300 s makes a tick too fine for b's 0.1 s: the message is about a's offset.
  EXPECT_EQ(first(R"("period": 1, "offset": 1e-300)", R"("period": 0.1)"), "sample_time.invalid /blocks/1/params/offset");
  // Incommensurate: the first block whose period is not the smallest value (b's offset) is a
  // (simulation.md), and its value in the message is its period.
  EXPECT_EQ(first(R"("period": 0.01)", R"("period": 0.01, "offset": 0.0033333333)"),
            "sample_time.incommensurate /blocks/1/params/period");
  // b is the first whose period is not the smallest (a's offset), but the message lists each
  // value once, 0.02 s as a's period: it says nothing of b's, and the pointer stays at b.
  EXPECT_EQ(first(R"("period": 0.02, "offset": 0.0033333333)", R"("period": 0.02)"), "sample_time.incommensurate /blocks/2");
}

// An unknown parameter whose name holds '/' or '~' is named by a valid JSON pointer (RFC 6901:
// '~' is ~0, '/' is ~1), which finds its line.
TEST(Diagnostics, AnUnknownParameterWithASlashInItsNameHasAnEscapedPointer) {
  const std::string d = only(diagram(R"([{"id": "c", "type": "constant", "params": {"va/l~ue": 1}}])", "[]"));
  EXPECT_EQ(d.rfind("error[param.unknown] /blocks/0/params/va~1l~0ue: block 'c' (constant) has no parameter 'va/l~ue'", 0), 0u) << d;
  EXPECT_NE(d.find("(line 2)"), std::string::npos) << d;
}

// A scope column that would be named "t" (the time column's name) comes from a label given in
// `labels` (the message points at them) or from a signal's source (it points at the block).
TEST(Diagnostics, AColumnNamedTPointsAtTheLabelsThatNameIt) {
  EXPECT_EQ(only(diagram(R"([{"id": "c", "type": "constant"}, {"id": "log", "type": "scope", "params": {"labels": ["t"]}}])",
                         R"([{"from": "c.y", "to": "log.u1"}])")),
            "error[param.value] /blocks/1/params/labels: block 'log' (scope) parameter 'labels': a column would be named 't', "
            "the name of the time column; give another label (line 2)");
}

}  // namespace
}  // namespace blockflow::testing
