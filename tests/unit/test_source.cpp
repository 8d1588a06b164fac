// The source manager: line table, line(), UTF-8 repair and the reported
// position of the first bad byte, utf8_length.
#include <catch2/catch.hpp>

#include <string>

#include "support/source.h"

using namespace sds;

namespace {
const std::string kFFFD = "\xEF\xBF\xBD";

size_t count(const std::string& s, const std::string& sub) {
  size_t n = 0;
  for (size_t p = s.find(sub); p != std::string::npos; p = s.find(sub, p + sub.size())) ++n;
  return n;
}
bool valid_utf8(std::string s) { return repair_utf8(s) == std::string::npos; }
}  // namespace

TEST_CASE("the line table has one entry per line start", "[source]") {
  SourceManager sm;
  FileId f = sm.add("a.genome", "ab\ncd\n\nlast");
  const SourceFile& sf = sm.file(f);
  CHECK(sf.path == "a.genome");
  CHECK(sf.line_starts == std::vector<size_t>{0, 3, 6, 7});
  CHECK(sf.line(1) == "ab");
  CHECK(sf.line(2) == "cd");
  CHECK(sf.line(3) == "");
  CHECK(sf.line(4) == "last");
  CHECK(sf.line(0) == "");
  CHECK(sf.line(5) == "");
  CHECK(sf.line(-3) == "");
}

TEST_CASE("a trailing newline starts an empty last line", "[source]") {
  SourceManager sm;
  FileId f = sm.add("b.genome", "x\n");
  CHECK(sm.file(f).line_starts.size() == 2);
  CHECK(sm.file(f).line(1) == "x");
  CHECK(sm.file(f).line(2) == "");
}

TEST_CASE("an empty file has one empty line", "[source]") {
  SourceManager sm;
  FileId f = sm.add("empty.genome", "");
  CHECK(sm.file(f).line_starts == std::vector<size_t>{0});
  CHECK(sm.file(f).line(1) == "");
}

TEST_CASE("line() drops the CR of CRLF but not a lone CR inside a line", "[source]") {
  SourceManager sm;
  FileId f = sm.add("crlf.genome", "one\r\ntwo\r\nth\rree\r\n\r\nend");
  const SourceFile& sf = sm.file(f);
  CHECK(sf.line(1) == "one");
  CHECK(sf.line(2) == "two");
  CHECK(sf.line(3) == "th\rree");
  CHECK(sf.line(4) == "");
  CHECK(sf.line(5) == "end");
}

TEST_CASE("file ids are dense and files stay valid as more are added", "[source]") {
  SourceManager sm;
  FileId a = sm.add("a", "first");
  const SourceFile* pa = &sm.file(a);
  for (int i = 0; i < 100; ++i) sm.add("f" + std::to_string(i), "text");
  CHECK(a == 0);
  CHECK(sm.size() == 101);
  CHECK(&sm.file(a) == pa);  // the reference survived reallocation
  CHECK(pa->text == "first");
  CHECK(sm.file(100).path == "f99");
  CHECK_THROWS(sm.file(101));
}

TEST_CASE("valid UTF-8 passes unchanged", "[source][utf8]") {
  std::string s = "ascii é → 😀 \xF4\x8F\xBF\xBF \xEF\xBB\xBF";  // incl. U+10FFFF and a BOM
  std::string before = s;
  CHECK(repair_utf8(s) == std::string::npos);
  CHECK(s == before);
}

TEST_CASE("stray continuation bytes and invalid lead bytes are replaced", "[source][utf8]") {
  std::string s = "ab\x80" "cd\xFF" "e\xFE";
  CHECK(repair_utf8(s) == 2);
  CHECK(s == "ab" + kFFFD + "cd" + kFFFD + "e" + kFFFD);
}

TEST_CASE("overlong encodings are invalid", "[source][utf8]") {
  for (std::string bad : {std::string("\xC0\xAF"), std::string("\xC1\xBF"), std::string("\xE0\x80\xAF"),
                          std::string("\xE0\x9F\xBF"), std::string("\xF0\x80\x80\xAF"), std::string("\xF0\x8F\xBF\xBF")}) {
    std::string s = "x" + bad + "y";
    INFO("overlong sequence of " << bad.size() << " bytes");
    CHECK(repair_utf8(s) == 1);
    CHECK(valid_utf8(s));
    CHECK(s.front() == 'x');
    CHECK(s.back() == 'y');
    CHECK(count(s, kFFFD) >= 1);
    CHECK(s.find(bad) == std::string::npos);
  }
  // The smallest non-overlong forms are fine.
  std::string ok = "\xC2\x80\xE0\xA0\x80\xF0\x90\x80\x80";
  CHECK(repair_utf8(ok) == std::string::npos);
}

TEST_CASE("UTF-16 surrogates and code points above U+10FFFF are invalid", "[source][utf8]") {
  for (std::string bad : {std::string("\xED\xA0\x80"), std::string("\xED\xBF\xBF"), std::string("\xED\xB0\x80"),
                          std::string("\xF4\x90\x80\x80"), std::string("\xF5\x80\x80\x80")}) {
    std::string s = "ab" + bad;
    CHECK(repair_utf8(s) == 2);
    CHECK(valid_utf8(s));
    CHECK(s.substr(0, 2) == "ab");
    CHECK(s.find(bad) == std::string::npos);
  }
  // Just below the surrogates is fine.
  std::string ok = "\xED\x9F\xBF";
  CHECK(repair_utf8(ok) == std::string::npos);
}

TEST_CASE("truncated sequences are replaced, mid-text and at the end", "[source][utf8]") {
  std::string mid = "a\xE2\x82" "b";  // "€" missing its last byte
  CHECK(repair_utf8(mid) == 1);
  CHECK(valid_utf8(mid));
  CHECK(mid.front() == 'a');
  CHECK(mid.back() == 'b');
  CHECK(count(mid, kFFFD) >= 1);

  std::string end = "abc\xF0\x9F\x98";  // "😀" cut off at the end of the file
  CHECK(repair_utf8(end) == 3);
  CHECK(valid_utf8(end));
  CHECK(end.substr(0, 3) == "abc");
  CHECK(end.size() > 3);
  CHECK(end.substr(end.size() - 3) == kFFFD);

  std::string lone = "\xC3";
  CHECK(repair_utf8(lone) == 0);
  CHECK(lone == kFFFD);
}

TEST_CASE("repair keeps the valid text around a bad byte intact", "[source][utf8]") {
  std::string s = "é\xFF→";
  CHECK(repair_utf8(s) == 2);
  CHECK(s == "é" + kFFFD + "→");
  std::string again = s;
  CHECK(repair_utf8(again) == std::string::npos);  // idempotent
  CHECK(again == s);
}

TEST_CASE("the manager repairs on load and reports the first bad position in code points", "[source][utf8]") {
  SourceManager sm;
  SourcePos bad{99, 99};
  FileId ok = sm.add("ok.genome", "fine\ntext é\n", &bad);
  CHECK(bad.line == 0);
  CHECK(sm.file(ok).text == "fine\ntext é\n");

  SourcePos pos;
  FileId f = sm.add("bad.genome", "line one\n  é→\xFFx \xFE\n", &pos);
  CHECK(pos.line == 2);
  CHECK(pos.col == 5);  // two spaces, é, → : the bad byte is the 5th code point
  const SourceFile& sf = sm.file(f);
  CHECK(sf.text == "line one\n  é→" + kFFFD + "x " + kFFFD + "\n");
  CHECK(sf.line(2) == "  é→" + kFFFD + "x " + kFFFD);

  SourcePos first;
  sm.add("first.genome", "\x80rest", &first);
  CHECK(first == SourcePos{1, 1});

  SourcePos last;
  sm.add("last.genome", "a\nb\nc\xC3", &last);
  CHECK(last == SourcePos{3, 2});

  // No out-parameter: still repaired.
  FileId q = sm.add("quiet.genome", "\xFF");
  CHECK(sm.file(q).text == kFFFD);
}

TEST_CASE("line starts are computed on the repaired text", "[source][utf8]") {
  SourceManager sm;
  FileId f = sm.add("r.genome", "\xFF\n\xFE\xFD\nz");
  const SourceFile& sf = sm.file(f);
  CHECK(sf.line(1) == kFFFD);
  CHECK(sf.line(2) == kFFFD + kFFFD);
  CHECK(sf.line(3) == "z");
}

TEST_CASE("utf8_length counts code points", "[source][utf8]") {
  CHECK(utf8_length("") == 0);
  CHECK(utf8_length("abc") == 3);
  CHECK(utf8_length("é") == 1);
  CHECK(utf8_length("→") == 1);
  CHECK(utf8_length("😀") == 1);
  CHECK(utf8_length("aé→😀z") == 5);
  CHECK(utf8_length(kFFFD) == 1);
  CHECK(utf8_length(std::string_view("a\0b", 3)) == 3);
}

TEST_CASE("SourcePos ordering", "[source]") {
  CHECK(SourcePos{1, 5} < SourcePos{2, 1});
  CHECK(SourcePos{2, 1} < SourcePos{2, 3});
  CHECK_FALSE(SourcePos{2, 3} < SourcePos{2, 3});
  CHECK(SourcePos{2, 3} == SourcePos{2, 3});
  CHECK_FALSE(SourceRange{}.valid());
  CHECK_FALSE((SourceRange{0, {}, {}}.valid()));
  CHECK((SourceRange{0, {1, 1}, {1, 2}}.valid()));
}
