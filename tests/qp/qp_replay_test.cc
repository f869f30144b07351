// End-to-end checks of the reflex_qp_replay command (its path comes from the build system as
// REFLEX_QP_REPLAY).

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "engine/qp_file.h"
#include "tests/qp/random_qp.h"
#include "tests/run_command.h"

#ifndef REFLEX_QP_REPLAY
#error "REFLEX_QP_REPLAY must name the reflex_qp_replay executable"
#endif

namespace reflex::engine {
namespace {

struct ReplayRun {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

ReplayRun RunReplay(const std::string& args) {
  ReplayRun run;
  run.exit_code = tests::RunCommand(std::string("'") + REFLEX_QP_REPLAY + "' " + args, &run.out);
  return run;
}

class QpReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("reflex_qp_replay_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  std::string File(const std::string& name) const { return (dir_ / name).string(); }
  std::string Quoted(const std::string& path) const { return "'" + path + "'"; }
  std::filesystem::path dir_;
};

TEST_F(QpReplayTest, Help) {
  const ReplayRun run = RunReplay("--help");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("usage: reflex_qp_replay"), std::string::npos) << run.out;
}

TEST_F(QpReplayTest, UsageErrors) {
  ReplayRun run = RunReplay("--bogus x.qp");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("error: unknown option '--bogus'"), std::string::npos) << run.out;
  run = RunReplay("");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("error: missing PATH"), std::string::npos) << run.out;
  run = RunReplay(Quoted(File("missing.qp")));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("missing.qp: error: no such file or folder"), std::string::npos)
      << run.out;
  run = RunReplay(Quoted(dir_.string()));  // empty folder
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("error: no *.qp file"), std::string::npos) << run.out;
}

TEST_F(QpReplayTest, MalformedFile) {
  std::ofstream(File("bad.qp")) << "reflex-qp 1\nn two\n";
  const ReplayRun run = RunReplay(Quoted(File("bad.qp")));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("bad.qp:2: error: found 'n two' (expected 'n <integer>'"),
            std::string::npos)
      << run.out;
}

TEST_F(QpReplayTest, OneFileWithKkt) {
  ik::qp::QpProblem p;  // Nocedal & Wright Example 16.4, optimum (1.4, 1.7), objective -6.45
  p.Resize(2, 3);
  p.H << 2, 0, 0, 2;
  p.g << -2, -5;
  p.A << 1, -2, -1, -2, -1, 2;
  p.lbA << -2, -6, -2;
  p.lb << 0, 0;
  WriteQpFile(File("nw.qp"), p);
  const ReplayRun run = RunReplay("--kkt " + Quoted(File("nw.qp")));
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("status optimal"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("objective -6.4"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("x = 1.3999"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("kkt: stationarity"), std::string::npos) << run.out;
}

TEST_F(QpReplayTest, UnboundedProblemIsReportedAsSuch) {
  // H = 0, g = (1, -2), no bound: the objective falls without limit along (-1, 2). The solver
  // once called this optimal with x = 1e10 (the regularised minimiser).
  ik::qp::QpProblem p;
  p.Resize(2, 0);
  p.g << 1, -2;
  WriteQpFile(File("unbounded.qp"), p);
  const ReplayRun run = RunReplay("--kkt " + Quoted(File("unbounded.qp")));
  EXPECT_EQ(run.exit_code, 1) << run.out;  // not optimal
  EXPECT_NE(run.out.find("unbounded.qp: status unbounded"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find(", regularized"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("status optimal"), std::string::npos) << run.out;
  // Bounding the variables makes it an ordinary problem again (optimum at the corner (-1, 1)).
  p.lb << -1, -1;
  p.ub << 1, 1;
  WriteQpFile(File("bounded.qp"), p);
  const ReplayRun bounded = RunReplay(Quoted(File("bounded.qp")));
  EXPECT_EQ(bounded.exit_code, 0) << bounded.out;
  EXPECT_NE(bounded.out.find("status optimal"), std::string::npos) << bounded.out;
  EXPECT_NE(bounded.out.find("x = -1 1"), std::string::npos) << bounded.out;
}

TEST_F(QpReplayTest, FolderIsASequenceInNameOrder) {
  std::mt19937_64 rng(5);
  ik::test::RandomQpSpec spec;
  spec.n = 7;
  spec.m = 12;
  spec.num_equalities = 3;
  const ik::qp::QpProblem base = ik::test::MakeRandomFeasibleQp(rng, spec);
  for (int t = 0; t < 3; ++t) {
    ik::qp::QpProblem p = base;
    p.g *= 1.0 + 0.01 * t;
    WriteQpFile(File("tick_" + std::to_string(t) + ".qp"), p);
  }
  std::ofstream(File("notes.txt")) << "not a qp file\n";
  ik::qp::QpProblem infeasible = base;
  infeasible.lbA(5) = 1e6;
  infeasible.ubA(5) = 1e7;
  infeasible.lb.setConstant(-1);
  infeasible.ub.setConstant(1);
  WriteQpFile(File("tick_3.qp"), infeasible);
  const ReplayRun run = RunReplay(Quoted(dir_.string()));
  EXPECT_EQ(run.exit_code, 1) << run.out;  // one problem is not optimal
  const std::size_t a = run.out.find("tick_0.qp: status optimal");
  const std::size_t b = run.out.find("tick_1.qp: status optimal");
  const std::size_t c = run.out.find("tick_2.qp: status optimal");
  const std::size_t d = run.out.find("tick_3.qp: status infeasible");
  ASSERT_NE(a, std::string::npos) << run.out;
  ASSERT_NE(b, std::string::npos) << run.out;
  ASSERT_NE(c, std::string::npos) << run.out;
  ASSERT_NE(d, std::string::npos) << run.out;
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);
  EXPECT_LT(c, d);
  EXPECT_NE(run.out.find("(warm)"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("notes.txt"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace reflex::engine
