// The diagnostics engine: ordering, de-duplication, notes, text and JSON
// rendering, the hard cap, and "did you mean" suggestions.
#include <catch2/catch.hpp>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/diagnostics.h"

using namespace sds;

namespace {
SourceRange rng(FileId f, int32_t l1, int32_t c1, int32_t l2, int32_t c2) { return SourceRange{f, {l1, c1}, {l2, c2}}; }
}  // namespace

TEST_CASE("diagnostics are sorted by file load order, then line, then column", "[diagnostics]") {
  SourceManager sm;
  FileId a = sm.add("a.genome", "line one\nline two\nline three\n");
  FileId b = sm.add("b.genome", "other\n");
  Diagnostics d(sm);
  d.error(rng(b, 1, 1, 1, 2), "b1");
  d.error(rng(a, 3, 1, 3, 2), "a3");
  d.warning(rng(a, 1, 5, 1, 6), "a1c5");
  d.error(rng(a, 1, 2, 1, 3), "a1c2");
  d.error(rng(a, 2, 1, 2, 2), "a2");
  std::vector<Diagnostic> s = d.sorted();
  REQUIRE(s.size() == 5);
  std::vector<std::string> msgs;
  for (const auto& x : s) msgs.push_back(x.message);
  CHECK(msgs == std::vector<std::string>{"a1c2", "a1c5", "a2", "a3", "b1"});
  CHECK(s[1].severity == Severity::Warning);
  CHECK(d.error_count() == 4);
  CHECK(d.has_errors());
}

TEST_CASE("the file order is load order, not the path's alphabetical order", "[diagnostics]") {
  SourceManager sm;
  FileId z = sm.add("z.genome", "x\n");
  FileId a = sm.add("a.genome", "x\n");
  Diagnostics d(sm);
  d.error(rng(a, 1, 1, 1, 2), "in a");
  d.error(rng(z, 1, 1, 1, 2), "in z");
  auto s = d.sorted();
  REQUIRE(s.size() == 2);
  CHECK(s[0].message == "in z");
  CHECK(s[1].message == "in a");
}

TEST_CASE("exact repeats are removed, distinct messages at one place are kept", "[diagnostics]") {
  SourceManager sm;
  FileId f = sm.add("f.genome", "gene g { when X > 1; }\n");
  Diagnostics d(sm);
  d.error(rng(f, 1, 15, 1, 16), "unknown name 'X'");
  d.error(rng(f, 1, 15, 1, 16), "unknown name 'X'");
  d.error(rng(f, 1, 15, 1, 16), "another problem");
  d.warning(rng(f, 1, 15, 1, 16), "unknown name 'X'");  // a warning is not a repeat of an error
  auto s = d.sorted();
  REQUIRE(s.size() == 3);
  int errors_named_x = 0;
  for (const auto& x : s) errors_named_x += x.message == "unknown name 'X'" && x.severity == Severity::Error;
  CHECK(errors_named_x == 1);
  // The rendered text shows the repeated error once.
  std::string text = d.render_text();
  size_t first = text.find("error: unknown name 'X'");
  REQUIRE(first != std::string::npos);
  CHECK(text.find("error: unknown name 'X'", first + 1) == std::string::npos);
}

TEST_CASE("notes stay attached to their diagnostic through sorting", "[diagnostics]") {
  SourceManager sm;
  FileId f = sm.add("f.genome", "protein A {}\nprotein A {}\n");
  Diagnostics d(sm);
  d.error(rng(f, 2, 9, 2, 10), "late");
  size_t i = d.error(rng(f, 2, 9, 2, 10), "duplicate definition of 'A'");
  d.note(i, rng(f, 1, 9, 1, 10), "'A' was first defined here");
  d.error(rng(f, 1, 1, 1, 2), "early");
  auto s = d.sorted();
  REQUIRE(s.size() == 3);
  CHECK(s[0].message == "early");
  CHECK(s[0].notes.empty());
  CHECK(s[1].message == "duplicate definition of 'A'");
  REQUIRE(s[1].notes.size() == 1);
  CHECK(s[1].notes[0].message == "'A' was first defined here");
  CHECK(s[1].notes[0].range.begin == SourcePos{1, 9});
  CHECK(s[2].message == "late");
  CHECK(s[2].notes.empty());

  CHECK(d.render_text() ==
        "f.genome:1:1: error: early\n"
        "protein A {}\n"
        "^\n"
        "f.genome:2:9: error: duplicate definition of 'A'\n"
        "protein A {}\n"
        "        ^\n"
        "f.genome:1:9: note: 'A' was first defined here\n"
        "protein A {}\n"
        "        ^\n"
        "f.genome:2:9: error: late\n"
        "protein A {}\n"
        "        ^\n");
}

TEST_CASE("a note for an unknown diagnostic index is ignored", "[diagnostics]") {
  SourceManager sm;
  FileId f = sm.add("f.genome", "x\n");
  Diagnostics d(sm);
  d.note(0, rng(f, 1, 1, 1, 2), "nothing to attach to");
  d.note(SIZE_MAX, rng(f, 1, 1, 1, 2), "nothing to attach to");
  CHECK(d.sorted().empty());
  CHECK(d.render_text().empty());
}

TEST_CASE("text rendering: location, source line and a caret under the range", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("my.genome", "gene g {\n  when Bicod > 0.3;\n}\n");
  Diagnostics d(sm);
  d.error(rng(f, 2, 8, 2, 13), "unknown name 'Bicod'; did you mean 'Bicoid'?");
  CHECK(d.render_text() ==
        "my.genome:2:8: error: unknown name 'Bicod'; did you mean 'Bicoid'?\n"
        "  when Bicod > 0.3;\n"
        "       ^~~~~\n");
}

TEST_CASE("text rendering: warnings say warning", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("w.genome", "abc\n");
  Diagnostics d(sm);
  d.warning(rng(f, 1, 2, 1, 3), "careful");
  CHECK(d.render_text() == "w.genome:1:2: warning: careful\nabc\n ^\n");
  CHECK_FALSE(d.has_errors());
  CHECK(d.error_count() == 0);
}

TEST_CASE("text rendering: an empty range still gets one caret", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("e.genome", "abcdef\n");
  Diagnostics d(sm);
  d.error(rng(f, 1, 4, 1, 4), "here");
  CHECK(d.render_text() == "e.genome:1:4: error: here\nabcdef\n   ^\n");
}

TEST_CASE("text rendering: tabs before the caret are preserved so it lines up", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("t.genome", "gene g {\n\t\twhen Q;\n}\n");
  Diagnostics d(sm);
  d.error(rng(f, 2, 8, 2, 9), "unknown name 'Q'");
  CHECK(d.render_text() ==
        "t.genome:2:8: error: unknown name 'Q'\n"
        "\t\twhen Q;\n"
        "\t\t     ^\n");
}

TEST_CASE("text rendering: multi-byte UTF-8 before and inside the range counts code points", "[diagnostics][render]") {
  SourceManager sm;
  // "é" is 2 bytes, "→" 3 bytes, "😀" 4 bytes: one column each.
  FileId f = sm.add("u.genome", "// é→😀 ok\nparam ñandú = x;\n");
  Diagnostics d(sm);
  d.error(rng(f, 1, 8, 1, 10), "first");     // "ok", after 3 multi-byte code points
  d.error(rng(f, 2, 7, 2, 12), "second");    // "ñandú": 5 code points, 7 bytes
  d.error(rng(f, 2, 15, 2, 16), "third");    // "x", after the multi-byte name
  CHECK(d.render_text() ==
        "u.genome:1:8: error: first\n"
        "// é→😀 ok\n"
        "       ^~\n"
        "u.genome:2:7: error: second\n"
        "param ñandú = x;\n"
        "      ^~~~~\n"
        "u.genome:2:15: error: third\n"
        "param ñandú = x;\n"
        "              ^\n");
}

TEST_CASE("text rendering: a range spanning lines underlines to the end of its first line", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("m.genome", "gene g {\n  when a and\n       b;\n}\n");
  Diagnostics d(sm);
  d.error(rng(f, 2, 8, 3, 9), "spans two lines");
  CHECK(d.render_text() ==
        "m.genome:2:8: error: spans two lines\n"
        "  when a and\n"
        "       ^~~~~\n");
}

TEST_CASE("text rendering: CRLF line endings do not leak into the source line", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("crlf.genome", "abc\r\ndef\r\n");
  Diagnostics d(sm);
  d.error(rng(f, 2, 1, 2, 4), "bad");
  CHECK(d.render_text() == "crlf.genome:2:1: error: bad\ndef\n^~~\n");
}

TEST_CASE("text rendering: a file without a position, and no file at all", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("nopos.genome", "x\n");
  Diagnostics d(sm);
  d.error(SourceRange{f, {}, {}}, "cannot read it");
  d.error(SourceRange{}, "no input files");
  // kNoFile sorts before every file.
  CHECK(d.render_text() ==
        "sdsc: error: no input files\n"
        "nopos.genome: error: cannot read it\n");
}

TEST_CASE("text rendering: very long lines are not echoed", "[diagnostics][render]") {
  SourceManager sm;
  std::string longline(500, 'a');
  FileId f = sm.add("long.genome", longline + "\n");
  Diagnostics d(sm);
  d.error(rng(f, 1, 10, 1, 11), "in a long line");
  CHECK(d.render_text() == "long.genome:1:10: error: in a long line\n");
}

TEST_CASE("text rendering: colour only when asked", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("c.genome", "abc\n");
  Diagnostics d(sm);
  d.error(rng(f, 1, 1, 1, 2), "msg");
  RenderOptions plain;
  CHECK(d.render_text(plain).find('\033') == std::string::npos);
  RenderOptions color;
  color.color = true;
  std::string c = d.render_text(color);
  CHECK(c.find("\033[1;31m") != std::string::npos);  // red "error"
  CHECK(c.find("\033[1;32m^") != std::string::npos);  // green caret
  CHECK(c.find("msg") != std::string::npos);
}

TEST_CASE("text rendering: the error limit stops the list with a count of the rest", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("l.genome", "a\nb\nc\nd\ne\n");
  Diagnostics d(sm);
  for (int i = 1; i <= 5; ++i) d.error(rng(f, i, 1, i, 2), "error " + std::to_string(i));
  RenderOptions o;
  o.error_limit = 2;
  CHECK(d.render_text(o) ==
        "l.genome:1:1: error: error 1\na\n^\n"
        "l.genome:2:1: error: error 2\nb\n^\n"
        "sdsc: note: 3 more errors not shown (--error-limit)\n");
  o.error_limit = 5;  // exactly the number of errors: no note
  std::string all = d.render_text(o);
  CHECK(all.find("more errors") == std::string::npos);
  CHECK(all.find("error 5") != std::string::npos);
  o.error_limit = 0;  // unlimited
  CHECK(d.render_text(o) == all);
}

TEST_CASE("text rendering: the count of errors not shown does not count repeats", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("l.genome", "a\nb\n");
  Diagnostics d(sm);
  for (int i = 0; i < 3; ++i) d.error(rng(f, 1, 1, 1, 2), "same");  // shown once
  d.error(rng(f, 2, 1, 2, 2), "other");
  RenderOptions o;
  o.error_limit = 1;
  CHECK(d.render_text(o) ==
        "l.genome:1:1: error: same\na\n^\n"
        "sdsc: note: 1 more errors not shown (--error-limit)\n");
  o.error_limit = 2;  // both distinct errors fit: no note at all
  CHECK(d.render_text(o).find("more errors") == std::string::npos);
}

TEST_CASE("text rendering: warnings do not count against the error limit", "[diagnostics][render]") {
  SourceManager sm;
  FileId f = sm.add("l.genome", "a\nb\nc\n");
  Diagnostics d(sm);
  d.warning(rng(f, 1, 1, 1, 2), "w1");
  d.error(rng(f, 2, 1, 2, 2), "e1");
  d.error(rng(f, 3, 1, 3, 2), "e2");
  RenderOptions o;
  o.error_limit = 1;
  std::string t = d.render_text(o);
  CHECK(t.find("warning: w1") != std::string::npos);
  CHECK(t.find("error: e1") != std::string::npos);
  CHECK(t.find("error: e2") == std::string::npos);
  CHECK(t.find("sdsc: note: 1 more errors not shown") != std::string::npos);
}

TEST_CASE("JSON rendering parses back with every field", "[diagnostics][json]") {
  SourceManager sm;
  FileId f = sm.add("j.genome", "protein A {}\nprotein A {}\n");
  Diagnostics d(sm);
  size_t i = d.error(rng(f, 2, 9, 2, 10), "duplicate definition of 'A'");
  d.note(i, rng(f, 1, 9, 1, 10), "first defined here");
  d.warning(rng(f, 1, 1, 1, 8), "a \"quoted\" warning");
  d.error(SourceRange{}, "no file");
  nlohmann::json j = nlohmann::json::parse(d.render_json());
  REQUIRE(j.contains("diagnostics"));
  CHECK(j["errors"] == 2);
  const auto& a = j["diagnostics"];
  REQUIRE(a.is_array());
  REQUIRE(a.size() == 3);

  CHECK(a[0]["file"] == "");
  CHECK(a[0]["line"] == 0);
  CHECK(a[0]["message"] == "no file");
  CHECK(a[0]["severity"] == "error");

  CHECK(a[1]["file"] == "j.genome");
  CHECK(a[1]["severity"] == "warning");
  CHECK(a[1]["message"] == "a \"quoted\" warning");
  CHECK(a[1]["line"] == 1);
  CHECK(a[1]["column"] == 1);
  CHECK(a[1]["end_line"] == 1);
  CHECK(a[1]["end_column"] == 8);
  CHECK(a[1]["notes"].empty());

  CHECK(a[2]["severity"] == "error");
  CHECK(a[2]["message"] == "duplicate definition of 'A'");
  CHECK(a[2]["line"] == 2);
  CHECK(a[2]["column"] == 9);
  CHECK(a[2]["end_line"] == 2);
  CHECK(a[2]["end_column"] == 10);
  REQUIRE(a[2]["notes"].size() == 1);
  CHECK(a[2]["notes"][0]["message"] == "first defined here");
  CHECK(a[2]["notes"][0]["file"] == "j.genome");
  CHECK(a[2]["notes"][0]["line"] == 1);
  CHECK(a[2]["notes"][0]["column"] == 9);
}

TEST_CASE("JSON rendering of nothing is an empty list", "[diagnostics][json]") {
  SourceManager sm;
  Diagnostics d(sm);
  nlohmann::json j = nlohmann::json::parse(d.render_json());
  CHECK(j["diagnostics"].is_array());
  CHECK(j["diagnostics"].empty());
  CHECK(j["errors"] == 0);
}

TEST_CASE("JSON rendering keeps UTF-8 messages and stays valid JSON for bad bytes", "[diagnostics][json]") {
  SourceManager sm;
  FileId f = sm.add("ü.genome", "x\n");
  Diagnostics d(sm);
  d.error(rng(f, 1, 1, 1, 2), "unknown name 'Bicoïd'");
  d.error(rng(f, 1, 1, 1, 2), std::string("raw byte \xFF here"));  // must not throw
  std::string out;
  REQUIRE_NOTHROW(out = d.render_json());
  nlohmann::json j = nlohmann::json::parse(out);
  REQUIRE(j["diagnostics"].size() == 2);
  CHECK(j["diagnostics"][0]["file"] == "ü.genome");
  bool found = false;
  for (const auto& x : j["diagnostics"]) found |= x["message"] == "unknown name 'Bicoïd'";
  CHECK(found);
}

TEST_CASE("the hard cap stops storing but keeps counting errors", "[diagnostics][cap]") {
  SourceManager sm;
  FileId f = sm.add("flood.genome", "x\n");
  Diagnostics d(sm);
  for (size_t i = 0; i < Diagnostics::kHardCap - 1; ++i) d.error(rng(f, 1, 1, 1, 2), "e" + std::to_string(i));
  CHECK_FALSE(d.saturated());
  d.error(rng(f, 1, 1, 1, 2), "last stored");
  CHECK(d.saturated());
  size_t dropped = d.error(rng(f, 1, 1, 1, 2), "dropped");
  CHECK(dropped == SIZE_MAX);
  d.note(dropped, rng(f, 1, 1, 1, 2), "a note to a dropped error");  // harmless
  d.warning(rng(f, 1, 1, 1, 2), "dropped warning");
  CHECK(d.error_count() == Diagnostics::kHardCap + 1);
  auto s = d.sorted();
  CHECK(s.size() == Diagnostics::kHardCap);
  CHECK(std::none_of(s.begin(), s.end(), [](const Diagnostic& x) { return x.message == "dropped"; }));
  std::string text = d.render_text();
  CHECK(text.find("sdsc: note: stopped storing diagnostics after 10000\n") != std::string::npos);
  // With an error limit the cap note is replaced by the limit note.
  RenderOptions o;
  o.error_limit = 3;
  std::string limited = d.render_text(o);
  CHECK(limited.find("stopped storing") == std::string::npos);
  CHECK(limited.find("sdsc: note: " + std::to_string(Diagnostics::kHardCap + 1 - 3) +
                     " more errors not shown (--error-limit)") != std::string::npos);
}

TEST_CASE("edit_distance is Levenshtein, case-insensitive", "[diagnostics][suggest]") {
  CHECK(edit_distance("", "") == 0);
  CHECK(edit_distance("abc", "") == 3);
  CHECK(edit_distance("", "abc") == 3);
  CHECK(edit_distance("kitten", "sitting") == 3);
  CHECK(edit_distance("Bicod", "Bicoid") == 1);
  CHECK(edit_distance("flaw", "lawn") == 2);
  CHECK(edit_distance("abc", "ABC") == 0);
  CHECK(edit_distance("abc", "acb") == 2);  // no transpositions
  CHECK(edit_distance("hunchback", "hunchback") == 0);
}

TEST_CASE("closest_name suggests only close candidates", "[diagnostics][suggest]") {
  std::vector<std::string> names = {"Bicoid", "Hunchback", "Kruppel", "radius"};
  CHECK(closest_name("Bicod", names) == "Bicoid");
  CHECK(closest_name("Hunchbak", names) == "Hunchback");
  CHECK(closest_name("Krupel", names) == "Kruppel");
  CHECK(closest_name("radious", names) == "radius");
  CHECK(closest_name("bicoid", names) == "Bicoid");  // case differences are free
  CHECK(closest_name("Zzzzzz", names).empty());
  CHECK(closest_name("Bicoid", {"Bicoid"}).empty());  // never suggests the name itself
  CHECK(closest_name("x", {}).empty());
  // Short names allow one edit; a third of the letters for longer ones.
  CHECK(closest_name("ab", {"ax"}) == "ax");
  CHECK(closest_name("ab", {"xy"}).empty());
  CHECK(closest_name("abcdef", {"abcxyf"}) == "abcxyf");    // 2 edits of 6
  CHECK(closest_name("abcdef", {"axcxyf"}).empty());        // 3 edits of 6
  // The nearest wins; on a tie the first candidate.
  CHECK(closest_name("gene1", {"gene12", "gene2"}) == "gene12");
  CHECK(closest_name("cat", {"bat", "hat"}) == "bat");
}

TEST_CASE("SDS_CHECK throws InternalError with file and line", "[diagnostics]") {
  try {
    SDS_CHECK(1 + 1 == 3, "arithmetic broke");
    FAIL("SDS_CHECK did not throw");
  } catch (const InternalError& e) {
    std::string w = e.what();
    CHECK(w.find("test_diagnostics.cpp:") != std::string::npos);
    CHECK(w.find("arithmetic broke") != std::string::npos);
  }
  CHECK_NOTHROW([] { SDS_CHECK(true, "fine"); }());
}
