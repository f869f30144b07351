#include "engine/qp_file.h"

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "ik/errors.h"
#include "tests/qp/random_qp.h"

namespace reflex::engine {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A fresh folder under the system temporary folder, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("reflex_qp_file_test_" + std::to_string(::getpid()) + "_" + info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

bool BitwiseEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  return a.size() == 0 ||
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

void ExpectBitwiseEqual(const ik::qp::QpProblem& a, const ik::qp::QpProblem& b) {
  EXPECT_TRUE(BitwiseEqual(a.H, b.H));
  EXPECT_TRUE(BitwiseEqual(a.g, b.g));
  EXPECT_TRUE(BitwiseEqual(a.A, b.A));
  EXPECT_TRUE(BitwiseEqual(a.lbA, b.lbA));
  EXPECT_TRUE(BitwiseEqual(a.ubA, b.ubA));
  EXPECT_TRUE(BitwiseEqual(a.lb, b.lb));
  EXPECT_TRUE(BitwiseEqual(a.ub, b.ub));
}

TEST(QpFileTest, RoundTripIsBitwiseExact) {
  TempDir dir;
  std::mt19937_64 rng(17);
  std::uniform_int_distribution<std::uint64_t> bits;
  for (int trial = 0; trial < 100; ++trial) {
    ik::qp::QpProblem p = ik::test::MakeRandomFeasibleQp(rng, ik::test::RandomIkSpec(rng));
    // Awkward values: subnormals, extremes, negative zero, values with 17 significant digits.
    p.g(0) = std::numeric_limits<double>::denorm_min();
    p.g(1) = -std::numeric_limits<double>::max();
    p.A(0, 0) = -0.0;
    p.A(1, 1) = 0.1 + 0.2;
    for (int k = 0; k < 5; ++k) {
      double v = 0.0;
      do {
        const std::uint64_t b = bits(rng);
        std::memcpy(&v, &b, sizeof v);
      } while (!std::isfinite(v));
      p.A(2, k) = v;
    }
    const std::string file = dir.File("p" + std::to_string(trial) + ".qp");
    WriteQpFile(file, p);
    const ik::qp::QpProblem q = ReadQpFile(file);
    ExpectBitwiseEqual(p, q);
    EXPECT_TRUE(std::signbit(q.A(0, 0)));
    EXPECT_EQ(q.lbA.size(), p.lbA.size());
  }
}

TEST(QpFileTest, InfinityNaNAndEmptyRows) {
  ik::qp::QpProblem p;
  p.Resize(2, 0);
  p.H.setIdentity();
  p.lb << -kInf, 0;
  p.ub << kInf, std::numeric_limits<double>::quiet_NaN();
  const std::string text = FormatQpText(p);
  // lbA and ubA have no data line; infinities and NaN are spelled out.
  EXPECT_NE(text.find("A\nlbA\nubA\nlb\n-inf 0\nub\ninf nan\n"), std::string::npos) << text;
  const ik::qp::QpProblem q = ParseQpText(text, "mem");
  EXPECT_EQ(q.num_rows(), 0);
  EXPECT_EQ(q.lb(0), -kInf);
  EXPECT_EQ(q.ub(0), kInf);
  EXPECT_TRUE(std::isnan(q.ub(1)));
}

TEST(QpFileTest, ReadsHandWrittenFileWithComments) {
  const std::string text =
      "# Nocedal & Wright, Example 16.4\n"
      "reflex-qp 1\n"
      "n 2   # variables\n"
      "m 3\n"
      "\n"
      "H\n"
      "  2 0\n"
      "  0 2\n"
      "g\n"
      "-2 -5\n"
      "A\n"
      "1 -2\n"
      "-1 -2\n"
      "-1 2\n"
      "lbA\n"
      "-2 -6 -2\n"
      "ubA\n"
      "+inf inf Infinity\r\n"
      "lb\n"
      "0 0\n"
      "ub\n"
      "inf 1e300\n";
  const ik::qp::QpProblem p = ParseQpText(text, "nw.qp");
  EXPECT_EQ(p.H(1, 1), 2.0);
  EXPECT_EQ(p.A(2, 1), 2.0);
  EXPECT_EQ(p.lbA(1), -6.0);
  EXPECT_EQ(p.ubA(2), kInf);
  EXPECT_EQ(p.ub(1), 1e300);
  EXPECT_TRUE(p.Validate(nullptr));
}

// The message of the InputError thrown for `text`.
std::string ErrorOf(const std::string& text) {
  try {
    (void)ParseQpText(text, "bad.qp");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

const char kGood[] =
    "reflex-qp 1\nn 2\nm 1\nH\n1 0\n0 1\ng\n1 2\nA\n1 1\nlbA\n0\nubA\n1\nlb\n-1 -1\nub\n1 1\n";

TEST(QpFileTest, MalformedFilesGiveTheDocumentedMessage) {
  ASSERT_EQ(ErrorOf(kGood), "no error");
  EXPECT_EQ(ErrorOf(""), "bad.qp:1: error: found end of file (expected header 'reflex-qp 1')");
  EXPECT_EQ(ErrorOf("qp 1\n"), "bad.qp:1: error: found 'qp 1' (expected header 'reflex-qp 1')");
  EXPECT_EQ(ErrorOf("reflex-qp 2\n"),
            "bad.qp:1: error: found unsupported format version '2' (expected header "
            "'reflex-qp 1')");
  EXPECT_EQ(ErrorOf("reflex-qp 1\nn x\n"),
            "bad.qp:2: error: found 'n x' (expected 'n <integer>' with 1 <= integer <= 100000)");
  EXPECT_EQ(ErrorOf("reflex-qp 1\nn 0\n"),
            "bad.qp:2: error: found 'n 0' (expected 'n <integer>' with 1 <= integer <= 100000)");
  EXPECT_EQ(ErrorOf("reflex-qp 1\n# c\nn 2\nm -1\n"),
            "bad.qp:4: error: found 'm -1' (expected 'm <integer>' with 0 <= integer <= 100000)");
  std::string text = kGood;
  // A row of H with one number too few.
  text.replace(text.find("0 1\ng"), 3, "0");
  EXPECT_EQ(ErrorOf(text),
            "bad.qp:6: error: found 1 numbers on line 2 of block 'H' (expected 2 numbers)");
  text = kGood;
  text.replace(text.find("1 2\nA"), 3, "1 two");
  EXPECT_EQ(ErrorOf(text),
            "bad.qp:8: error: found 'two' in block 'g' (expected a number, inf, -inf or nan)");
  text = kGood;
  text.replace(text.find("g\n1 2\n"), 6, "");  // block g missing: A comes instead
  EXPECT_EQ(ErrorOf(text), "bad.qp:7: error: found 'A' (expected block name 'g')");
  text = kGood;
  text.replace(text.find("lbA\n0\n"), 6, "lbA\n");  // data line of lbA missing
  EXPECT_EQ(ErrorOf(text),
            "bad.qp:12: error: found 'ubA' (expected 1 line of 1 number in block 'lbA')");
  text = kGood;
  text.resize(text.size() - 4);  // "1 1\n" of ub cut off
  EXPECT_EQ(ErrorOf(text),
            "bad.qp:17: error: found end of file (expected 1 line of 2 numbers in block 'ub')");
  EXPECT_EQ(ErrorOf(std::string(kGood) + "extra 1\n"),
            "bad.qp:19: error: found 'extra 1' after block 'ub' (expected end of file)");
}

TEST(QpFileTest, OutOfRangeNumberIsMalformed) {
  std::string text = kGood;
  text.replace(text.find("1 0\n0 1"), 3, "1e999 0");
  EXPECT_EQ(ErrorOf(text),
            "bad.qp:5: error: found '1e999' in block 'H' (expected a number, inf, -inf or nan)");
}

TEST(QpFileTest, MissingFileAndFolder) {
  TempDir dir;
  try {
    (void)ReadQpFile(dir.File("none.qp"));
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        dir.File("none.qp") + ": error: cannot open file (expected a readable reflex-qp file)");
  }
  EXPECT_THROW((void)ReadQpFile(dir.File("")), InputError);
}

TEST(QpFileTest, WriteReplacesAtomicallyAndLeavesNoTemporary) {
  TempDir dir;
  const std::string file = dir.File("a.qp");
  ik::qp::QpProblem p = ParseQpText(kGood, "good");
  WriteQpFile(file, p);
  p.g(0) = 42.0;
  WriteQpFile(file, p);  // overwrite
  EXPECT_EQ(ReadQpFile(file).g(0), 42.0);
  int entries = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(file).parent_path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  // A folder that does not exist: the write fails and nothing is created.
  EXPECT_THROW(WriteQpFile(dir.File("no/such/folder/b.qp"), p), std::exception);
  // Inconsistent sizes are refused before anything is written.
  p.ub.resize(3);
  EXPECT_THROW(WriteQpFile(dir.File("c.qp"), p), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.File("c.qp")));
}

}  // namespace
}  // namespace reflex::engine
