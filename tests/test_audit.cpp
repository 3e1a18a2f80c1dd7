// The audit log's writer (src/service/audit_log.hpp): lines that parse back to what was
// given, cut lines that stay JSON, rotation by size that keeps the newest lines, appending
// across restarts. End to end (serve, SIGKILL, a full disk): test_serve's ServeAudit.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "service/audit_log.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

std::vector<nlohmann::json> read_lines(const std::filesystem::path& file) {
  std::vector<nlohmann::json> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    out.push_back(nlohmann::json::parse(line));  // throws on a line that is not JSON
  return out;
}

std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST(AuditLine, ParsesBackToWhatWasGiven) {
  const std::string reason = "sensor \"left\": stale\n\tno frame\x01 for 0.5 s \\ (limit)";
  cg::AuditLine l("fault", 123456789, 1'798'200'000'123'456'789, 42);
  l.text("reason", reason)
      .number("d", 0.25)
      .number("nan", std::nan(""))
      .integer("n", -7)
      .boolean("b", true);
  const std::string_view text = l.finish();
  ASSERT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << "one line";
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["event"], "fault");
  EXPECT_EQ(j["reason"], reason);
  EXPECT_EQ(j["t_mono_ns"], 123456789);
  EXPECT_EQ(j["t_sim_ns"], 42);
  // 1798200000 s after the epoch is 2026-12-25T12:00:00 UTC (date -u -d @1798200000).
  EXPECT_EQ(j["t_wall"], "2026-12-25T12:00:00.123456Z");
  EXPECT_EQ(j["d"], 0.25);
  EXPECT_TRUE(j["nan"].is_null());
  EXPECT_EQ(j["n"], -7);
  EXPECT_EQ(j["b"], true);
  EXPECT_FALSE(j.contains("truncated"));
}

TEST(AuditLine, AValueTooLongIsCutAndTheLineStaysJson) {
  const std::string reason(20000, '"');  // each escapes to two characters
  cg::AuditLine l("mode", 1, 0, -1);
  l.text("reason", reason).text("after", "dropped");
  const std::string_view text = l.finish();
  EXPECT_LE(text.size(), 8192u);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["truncated"], true);
  EXPECT_FALSE(j.contains("after"));
  EXPECT_FALSE(j.contains("t_sim_ns"));
  const std::string cut = j["reason"];
  EXPECT_GT(cut.size(), 3000u);
  EXPECT_EQ(cut.substr(cut.size() - 3), "...");
}

// Review (helper-25): a cut could land inside a key or before a number, or split a UTF-8
// character; bytes that are not UTF-8 went through. Every length of a reason around the
// buffer's size, of ASCII, two-, three- and four-byte characters and stray bytes, with fields
// after it: each line parses as JSON (nlohmann checks UTF-8).
TEST(AuditLine, EveryCutIsValidJson) {
  const std::string pieces[] = {"a",  "\xc3\xa9", "\xe2\x82\xac", "\xf0\x9f\x98\x80",
                                "\"", "\xff",     "\xc3",         "\xed\xa0\x80"};
  for (const std::string& piece : pieces) {
    std::string reason;
    for (std::size_t n = 3900; n < 8300; n += 1) {  // quotes escape to two bytes: from 3900
      while (reason.size() < n)
        reason += piece;
      cg::AuditLine l("mode", 1, 0, -1);
      l.text("reason", reason).number("speed_scaling", 0.5).integer("n", 7).text("x", "y");
      const std::string line(l.finish());
      nlohmann::json j;
      ASSERT_NO_THROW(j = nlohmann::json::parse(line)) << "piece " << piece << ", n " << n;
      ASSERT_EQ(line.back(), '\n');
      ASSERT_LE(line.size(), 8192u);
    }
  }
  cg::AuditLine l("mode", 1, 0, -1);
  l.text("reason", "caf\xc3\xa9 \xff\xfe ok");
  const nlohmann::json j = nlohmann::json::parse(l.finish());
  EXPECT_EQ(j["reason"], "caf\xc3\xa9 ?? ok");
}

TEST(AuditLog, RotatesBySizeAndKeepsTheNewestLines) {
  const std::filesystem::path dir = fresh_dir("audit_rotate");
  cg::AuditOptions o;
  o.path = dir / "audit.jsonl";
  o.max_bytes = 4096;
  o.keep = 2;
  constexpr int kLines = 100;
  {
    cg::AuditLog log(o);
    for (int i = 0; i < kLines; ++i) {
      cg::AuditLine l("mode", i, 0, -1);
      l.integer("i", i).text("pad", std::string(150, 'x'));
      ASSERT_TRUE(log.append(l.finish())) << log.error();
    }
    EXPECT_TRUE(log.flush());
    EXPECT_EQ(log.error(), nullptr);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "audit.jsonl.3")) << "keep: 2";
  // Oldest first: .2, .1, the file; the lines run on without a gap and end with the last.
  std::vector<int> seen;
  for (const char* name : {"audit.jsonl.2", "audit.jsonl.1", "audit.jsonl"}) {
    ASSERT_TRUE(std::filesystem::exists(dir / name)) << name;
    EXPECT_LE(std::filesystem::file_size(dir / name), o.max_bytes) << name;
    for (const nlohmann::json& j : read_lines(dir / name))
      seen.push_back(j["i"]);
  }
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), kLines - 1);
  for (std::size_t k = 1; k < seen.size(); ++k)
    EXPECT_EQ(seen[k], seen[k - 1] + 1) << "at " << k;
  // The two full rotated files hold max_bytes / line lines each, the current one at least one.
  const std::size_t line_bytes =
      std::filesystem::file_size(dir / "audit.jsonl.1") / read_lines(dir / "audit.jsonl.1").size();
  EXPECT_GE(seen.size(), 2 * (o.max_bytes / line_bytes) + 1);
}

TEST(AuditLog, ARestartAppends) {
  const std::filesystem::path dir = fresh_dir("audit_append");
  cg::AuditOptions o;
  o.path = dir / "audit.jsonl";
  for (int run = 0; run < 2; ++run) {
    cg::AuditLog log(o);
    cg::AuditLine l("start", run, 0, -1);
    ASSERT_TRUE(log.append(l.integer("run", run).finish()));
  }
  const auto lines = read_lines(o.path);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["run"], 0);
  EXPECT_EQ(lines[1]["run"], 1);
}

TEST(AuditLog, AfterACutLineTheNextRunStartsALineOfItsOwn) {
  const std::filesystem::path dir = fresh_dir("audit_cut");
  cg::AuditOptions o;
  o.path = dir / "audit.jsonl";
  std::ofstream(o.path, std::ios::binary) << "{\"t_mono_ns\":1,\"event\":\"mo";  // a full disk
  {
    cg::AuditLog log(o);
    cg::AuditLine l("start", 2, 0, -1);
    ASSERT_TRUE(log.append(l.finish()));
  }
  const std::string text = cg::test::read_text(o.path);
  const std::size_t nl = text.find('\n');
  ASSERT_NE(nl, std::string::npos);
  EXPECT_EQ(text.substr(0, nl), "{\"t_mono_ns\":1,\"event\":\"mo");
  EXPECT_EQ(nlohmann::json::parse(text.substr(nl + 1))["event"], "start");
}

// How the run before ended (the restart latch's input; review helper-26's cases).
TEST(AuditLog, ThePreviousRunsEndIsReadFromItsLastLine) {
  using End = cg::AuditLog::PreviousEnd;
  const std::filesystem::path dir = fresh_dir("audit_end");
  cg::AuditOptions o;
  o.path = dir / "audit.jsonl";
  const auto end_with = [&](const std::string& text, const std::string& older = "") {
    std::filesystem::remove(o.path);
    std::filesystem::remove(dir / "audit.jsonl.1");
    if (!text.empty() || !older.empty())
      std::ofstream(o.path, std::ios::binary) << text;
    if (!older.empty())
      std::ofstream(dir / "audit.jsonl.1", std::ios::binary) << older;
    const cg::AuditLog log(o);
    return std::make_pair(log.previous_end(), log.previous_last_event());
  };
  const std::string start = "{\"t_mono_ns\":1,\"event\":\"start\"}\n";
  const std::string clean =
      "{\"t_mono_ns\":2,\"event\":\"stop\",\"latched\":false,\"cell_sha256\":\"ab\"}\n";
  const std::string held =
      "{\"t_mono_ns\":2,\"event\":\"stop\",\"latched\":true,\"cell_sha256\":\"ab\"}\n";
  EXPECT_EQ(end_with("").first, End::kNone);
  EXPECT_EQ(end_with(start + clean), std::make_pair(End::kStopped, std::string("stop")));
  EXPECT_EQ(end_with(start + held), std::make_pair(End::kUnclean, std::string("stop")));
  EXPECT_EQ(end_with(start), std::make_pair(End::kUnclean, std::string("start")));
  EXPECT_EQ(end_with(start + "{\"t_mono_ns\":3,\"event\":\"mo"),
            std::make_pair(End::kUnclean, std::string("a cut line")));
  // A cut line that got its newline at a later start, and that start died before its own.
  EXPECT_EQ(end_with(start + "{\"t_mono_ns\":3,\"event\":\"stop\",\"latch\n").second, "a cut line");
  EXPECT_EQ(end_with("{\"no_event\":1}\n"),
            std::make_pair(End::kUnclean, std::string("an unreadable line")));
  // Rotated just before the end: the rotated file speaks.
  EXPECT_EQ(end_with("", start + clean).first, End::kStopped);
  EXPECT_EQ(end_with("", start).first, End::kUnclean);
}

TEST(AuditLog, ALogThatCannotBeOpenedNamesTheFile) {
  cg::AuditOptions o;
  o.path = "/nonexistent-dir-cobot-guard/audit.jsonl";
  try {
    cg::AuditLog log(o);
    FAIL() << "opened";
  } catch (const cg::AuditError& e) {
    EXPECT_NE(std::string(e.what()).find(o.path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
  o.path = "/dev/full";
  EXPECT_THROW(cg::AuditLog{o}, cg::AuditError) << "not a regular file";
  // A FIFO nobody reads: refused at once (review: serve hung in open).
  o.path = fresh_dir("audit_fifo") / "fifo";
  ASSERT_EQ(::mkfifo(o.path.c_str(), 0600), 0);
  try {
    cg::AuditLog log(o);
    FAIL() << "opened a FIFO";
  } catch (const cg::AuditError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(o.path.string()), std::string::npos) << e.what();
  }
}

TEST(FileSha256, MatchesTheStandardsTestVector) {
  // FIPS 180-2, appendix B.1: SHA-256("abc").
  const std::filesystem::path f = fresh_dir("audit_sha") / "abc";
  std::ofstream(f, std::ios::binary) << "abc";
  EXPECT_EQ(cg::file_sha256(f), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(cg::file_sha256("/nonexistent"), "");
}
