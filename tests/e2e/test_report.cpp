// SPDX-License-Identifier: MIT
// accelcal report end to end: the page is self-contained, carries the
// parameters and four plots for each kind of model, fails cleanly, and — when
// a headless Chromium is available (CI requires it) — really renders.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class Report : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    for (char& c : name) c = (c == '/') ? '_' : c;
    dir_ = fs::temp_directory_path() / ("accelcal_report_" + std::to_string(::getpid()) + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  int run(const std::string& cmd) const {
    const int status = std::system(("cd '" + dir_.string() + "' && " + cmd).c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  int tool(const std::string& args) const {
    return run(std::string(ACCELCAL_TOOL_COMMAND) + " " + args + " >out.txt 2>err.txt");
  }

  fs::path dir_;
};

// simulate → calibrate → report for each model and method.
TEST_P(Report, IsSelfContainedWithFourPlots) {
  ASSERT_EQ(tool(std::string("simulate ") + GetParam() + " --seed 3 --out rec.csv"), 0);
  ASSERT_EQ(tool("calibrate --input rec.csv --out cal.json"), 0) << slurp(dir_ / "err.txt");
  ASSERT_EQ(tool("report --cal cal.json --input rec.csv --out report.html"), 0)
      << slurp(dir_ / "err.txt");
  const std::string html = slurp(dir_ / "report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(count(html, "<svg "), 4u);
  EXPECT_EQ(count(html, "</svg>"), 4u);
  EXPECT_NE(html.find("<table class=\"params\">"), std::string::npos);
  EXPECT_NE(html.find("&plusmn;"), std::string::npos);
  // Nothing to fetch: no src/href attributes, no URL but the SVG namespace.
  EXPECT_EQ(html.find(" src="), std::string::npos);
  EXPECT_EQ(html.find(" href="), std::string::npos);
  EXPECT_EQ(count(html, "http"), count(html, "http://www.w3.org/2000/svg"));
  // The shaded poses: one span per pose found in the recording plot.
  EXPECT_GE(count(html, "class=\"span\""), 8u);
}

INSTANTIATE_TEST_SUITE_P(Models, Report,
                         ::testing::Values("--preset study-1axis --mode fixture",
                                           "--preset study-2axis --mode fixture",
                                           "--preset study-2axis",
                                           "--preset mems-3axis --mode fixture",
                                           "--preset mems-3axis"));

TEST_F(Report, FailsCleanlyAndLeavesTheOutputAlone) {
  ASSERT_EQ(tool("simulate --preset mems-3axis --seed 3 --out rec.csv"), 0);
  ASSERT_EQ(tool("calibrate --input rec.csv --out cal.json"), 0);
  ASSERT_EQ(tool("simulate --preset study-2axis --seed 3 --out two.csv"), 0);
  std::ofstream(dir_ / "report.html") << "keep me";
  // A 2-axis recording with a 3-axis calibration: bad input, nothing written.
  EXPECT_EQ(tool("report --cal cal.json --input two.csv --out report.html"), 2);
  EXPECT_NE(slurp(dir_ / "err.txt").find("3-axis calibration"), std::string::npos);
  EXPECT_EQ(slurp(dir_ / "report.html"), "keep me");
  EXPECT_EQ(tool("report --cal missing.json --input rec.csv --out new.html"), 2);
  EXPECT_FALSE(fs::exists(dir_ / "new.html"));
  EXPECT_EQ(tool("report --cal cal.json --input rec.csv"), 2);  // --out is required
}

#ifdef ACCELCAL_CHROMIUM
// The page in a real browser: its own script counts the plots laid out with a
// non-empty box and marks <body>; a screenshot has content.
TEST_F(Report, RendersInAHeadlessBrowser) {
  ASSERT_EQ(tool("simulate --preset mems-3axis --mode fixture --seed 3 --out rec.csv"), 0);
  ASSERT_EQ(tool("calibrate --input rec.csv --out cal.json"), 0);
  ASSERT_EQ(tool("report --cal cal.json --input rec.csv --out report.html"), 0);
  const std::string browser = std::string("'") + ACCELCAL_CHROMIUM +
                              "' --headless --no-sandbox --disable-gpu --hide-scrollbars "
                              "--user-data-dir='" +
                              (dir_ / "profile").string() + "' --virtual-time-budget=5000 ";
  const std::string url = "file://" + (dir_ / "report.html").string();
  ASSERT_EQ(run(browser + "--dump-dom '" + url + "' >dom.html 2>browser.log"), 0)
      << slurp(dir_ / "browser.log");
  const std::string dom = slurp(dir_ / "dom.html");
  // (No std::regex: GCC 12 warns inside it under the sanitizers.)
  const std::string mark = "data-plots-rendered=\"";
  const std::size_t at = dom.find(mark);
  ASSERT_NE(at, std::string::npos)
      << "the page's check did not run; DOM starts: " << dom.substr(0, 300);
  EXPECT_EQ(dom.substr(at + mark.size(), 2), "4\"");
  ASSERT_EQ(run(browser + "--window-size=1000,2000 --screenshot='" + (dir_ / "shot.png").string() +
                "' '" + url + "' >/dev/null 2>>browser.log"),
            0)
      << slurp(dir_ / "browser.log");
  const std::string png = slurp(dir_ / "shot.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  // A blank page compresses to a few kB; four plots and tables do not.
  EXPECT_GT(png.size(), 50000u);
}
#endif

}  // namespace
