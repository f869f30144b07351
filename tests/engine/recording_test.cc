// The run's records as files (engine/recording.h): timeseries.csv, obstacles.csv and
// joint_events.csv read back with an RFC 4180 reader written here (not the writer's code), for
// 0, 1, 16, 17 and 4096 obstacles whose names hold commas, quotes, spaces and non-ASCII text;
// the joint-limit events against the records they come from.

#include "engine/recording.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/simulator.h"
#include "tests/engine/test_scenarios.h"

namespace reflex::engine {
namespace {

using Row = std::vector<std::string>;

// RFC 4180 (section 2): records end with a line break (CRLF, or LF as written here), fields are
// separated by commas, a field may be enclosed in double quotes, and then holds commas, line
// breaks and quotes (doubled). A quote inside an unquoted field, or text after a closing quote,
// is malformed and throws.
std::vector<Row> ParseCsv(const std::string& text) {
  std::vector<Row> rows;
  Row row;
  std::string field;
  bool quoted = false;      // Inside a quoted field.
  bool was_quoted = false;  // The current field was quoted (only a separator may follow).
  bool any = false;         // Something was read on this record.
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c != '"') {
        field += c;
      } else if (i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else {
        quoted = false;
        was_quoted = true;
      }
      continue;
    }
    if (c == ',') {
      row.push_back(field);
      field.clear();
      was_quoted = false;
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      row.push_back(field);
      rows.push_back(row);
      row.clear();
      field.clear();
      was_quoted = false;
      any = false;
    } else if (c == '"') {
      if (!field.empty() || was_quoted) throw std::runtime_error("quote inside a field");
      quoted = true;
      any = true;
    } else {
      if (was_quoted) throw std::runtime_error("text after a closing quote");
      field += c;
      any = true;
    }
  }
  if (quoted) throw std::runtime_error("unterminated quoted field");
  if (any || !field.empty()) {
    row.push_back(field);
    rows.push_back(row);
  }
  return rows;
}

TEST(CsvReaderTest, ReadsTheRfc4180Cases) {
  const auto rows = ParseCsv("a,\"b,c\",\"d \"\"e\"\"\"\n\"multi\nline\",,x\r\n");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], (Row{"a", "b,c", "d \"e\""}));
  EXPECT_EQ(rows[1], (Row{"multi\nline", "", "x"}));
  EXPECT_THROW(ParseCsv("a\"b\n"), std::runtime_error);
  EXPECT_THROW(ParseCsv("\"a\"b\n"), std::runtime_error);
  EXPECT_THROW(ParseCsv("\"a\n"), std::runtime_error);
}

TEST(CsvFieldTest, QuotesWhatNeedsIt) {
  auto field = [](const std::string& v) {
    std::string out;
    CsvField(&out, v);
    return out;
  };
  EXPECT_EQ(field("ball"), "ball");
  EXPECT_EQ(field("a,b"), "\"a,b\"");
  EXPECT_EQ(field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(field("Kugel ö"), "\"Kugel ö\"");
  EXPECT_EQ(field(" lead"), "\" lead\"");
  EXPECT_EQ(field("two\nlines"), "\"two\nlines\"");
  for (const std::string v : {"a,b", "say \"hi\"", "Kugel ö", "two\nlines", ""}) {
    const auto rows = ParseCsv(field(v) + "\n");
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0], Row{v});
  }
}

// A name with every character that needs quoting: comma, quote, non-ASCII, spaces.
std::string HostileName(int i) { return "ball " + std::to_string(i) + ", \"Kugel\" ö — 球"; }

// `count` static spheres of 1 cm: the first sixteen 0.6–0.75 m from the base at the arm's side
// (near), the rest 3 m and more away (far); with more than 16, obstacle 0 is moved far and
// obstacles count−16 … count−1 are the near ones, so the nearest 16 are not the first 16.
Scenario WithObstacles(int count) {
  Scenario s = testing::BaxterLiftScenario();
  s.duration = 0.05;  // 5 ticks
  const int near_begin = count > kMaxRecordedObstacles ? count - kMaxRecordedObstacles : 0;
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d p;
    if (i >= near_begin) {
      const int j = i - near_begin;
      p = Eigen::Vector3d(0.2 + 0.01 * j, -0.5, 0.0);
    } else {
      p = Eigen::Vector3d(3.0 + 0.001 * i, 3.0, 0.0);
    }
    s.obstacles.emplace_back(HostileName(i), 0.01, world::collision::MakeStaticMotion(p));
  }
  return s;
}

std::map<std::string, int> Columns(const Row& header) {
  std::map<std::string, int> c;
  for (int i = 0; i < static_cast<int>(header.size()); ++i)
    c[header[static_cast<std::size_t>(i)]] = i;
  return c;
}

class RecordingTest : public ::testing::TestWithParam<int> {};

TEST_P(RecordingTest, HeaderAndRowsAgreeAndNamesSurvive) {
  const int count = GetParam();
  Simulator sim(WithObstacles(count));
  const SimulationResult& r = sim.Run();
  ASSERT_TRUE(r.completed);
  const int n = sim.chain().num_joints();
  const std::set<std::string> statuses = {"optimal",    "infeasible",    "max_iterations",
                                          "not_convex", "invalid_input", "numerical_error",
                                          "unbounded"};

  // timeseries.csv: fixed width, 4n + 35 fields, whatever the number of obstacles.
  const auto ts = ParseCsv(TimeseriesCsv(sim));
  ASSERT_EQ(ts.size(), r.ticks.size() + 1);
  ASSERT_EQ(ts[0].size(), static_cast<std::size_t>(4 * n + 35));
  const auto col = Columns(ts[0]);
  for (std::size_t k = 1; k < ts.size(); ++k) {
    ASSERT_EQ(ts[k].size(), ts[0].size()) << "row " << k;
    // The columns after the obstacles' used to shift: qp_status must read a status.
    EXPECT_TRUE(statuses.count(ts[k][static_cast<std::size_t>(col.at("qp_status"))]))
        << ts[k][static_cast<std::size_t>(col.at("qp_status"))];
    EXPECT_EQ(std::stod(ts[k][static_cast<std::size_t>(col.at("t"))]), r.ticks[k - 1].t);
    const std::string& d = ts[k][static_cast<std::size_t>(col.at("min_distance"))];
    if (count == 0) {
      EXPECT_EQ(d, "inf");
    } else {
      EXPECT_NEAR(std::stod(d), r.ticks[k - 1].min_distance, 1e-9 * (1 + std::abs(std::stod(d))));
    }
    // The named rows, last: they read back as written, hostile obstacle names and all.
    const ik::TickDiagnostics& diag = r.ticks[k - 1].diagnostics;
    EXPECT_EQ(ts[k][static_cast<std::size_t>(col.at("qp_binding"))],
              JoinRowNames(sim.controller(), diag.qp_binding));
    EXPECT_EQ(ts[k][static_cast<std::size_t>(col.at("qp_violated"))],
              JoinRowNames(sim.controller(), diag.qp_violated));
    EXPECT_EQ(ts[k][static_cast<std::size_t>(col.at("qp_conflict"))],
              JoinRowNames(sim.controller(), diag.qp_conflict));
    const std::string& self = ts[k][static_cast<std::size_t>(col.at("self_distance"))];
    EXPECT_NEAR(std::stod(self), r.ticks[k - 1].self_distance,
                1e-9 * (1 + std::abs(r.ticks[k - 1].self_distance)));
  }

  // obstacles.csv: long format, 7 fields a row, min(count, 16) rows a tick.
  const auto ob = ParseCsv(ObstaclesCsv(sim));
  ASSERT_GE(ob.size(), 1u);
  EXPECT_EQ(ob[0], (Row{"t", "obstacle", "name", "x", "y", "z", "distance"}));
  const int per_tick = std::min(count, kMaxRecordedObstacles);
  ASSERT_EQ(ob.size(), 1 + r.ticks.size() * static_cast<std::size_t>(per_tick));
  const int near_begin = count > kMaxRecordedObstacles ? count - kMaxRecordedObstacles : 0;
  for (std::size_t i = 1; i < ob.size(); ++i) {
    ASSERT_EQ(ob[i].size(), 7u) << "row " << i;
    const int index = std::stoi(ob[i][1]);
    EXPECT_EQ(ob[i][2], HostileName(index));
    // With ≤ 16 obstacles every one, in order; with more, exactly the 16 nearest (the near
    // block), in index order.
    const int slot = static_cast<int>((i - 1) % static_cast<std::size_t>(per_tick));
    EXPECT_EQ(index, near_begin + slot) << "row " << i;
    // No recorded distance is below the tick's nearest (10 significant digits printed).
    const std::size_t tick = (i - 1) / static_cast<std::size_t>(per_tick);
    EXPECT_GE(std::stod(ob[i][6]), r.ticks[tick].min_distance * (1 - 1e-9));
  }

  // joint_events.csv: parses, 6 fields.
  const auto je = ParseCsv(JointEventsCsv(sim));
  ASSERT_GE(je.size(), 1u);
  for (const Row& row : je) EXPECT_EQ(row.size(), 6u);
}

INSTANTIATE_TEST_SUITE_P(Obstacles, RecordingTest, ::testing::Values(0, 1, 16, 17, 4096));

TEST(NamedRowsTest, CollisionRowsAreNamedAfterTheWorldsLinksAndObstacles) {
  // The simulator gives the controller the world's pair names (CollisionWorld::PairNames):
  // every link–obstacle pair id names "collision <arm link> ↔ <obstacle>".
  Simulator sim(WithObstacles(2));
  const ik::IkController& c = sim.controller();
  int collision = -1;
  for (int b = 0; b < c.layout().num_blocks(); ++b) {
    if (std::string(c.layout().block(b).kind()) == "collision") collision = b;
  }
  ASSERT_GE(collision, 0);
  const world::collision::CollisionWorld& w = sim.world();
  ASSERT_GT(w.num_arm_links(), 3);
  for (int o = 0; o < 2; ++o) {
    for (int link = 0; link < w.num_arm_links(); ++link) {
      const ik::constraints::QpRowRef row{static_cast<std::int16_t>(collision),
                                          ik::qp::QpSide::kUpper,
                                          o * world::collision::ProximityPair::kIdStride + link};
      EXPECT_EQ(c.RowName(row),
                "collision " + w.arm_link_name(link) + " ↔ " + w.obstacle(o).name());
    }
  }
  EXPECT_EQ(c.RowName({ik::constraints::QpRowRef::kJointBounds, ik::qp::QpSide::kLower, 0}),
            "joint " + sim.chain().description().joints[0].name + " lower");
}

TEST(NamedRowsTest, SummaryCountsTheTicksThatListEachRow) {
  // The lift with a hand speed cap below its speed: the cap binds, and makes the strict QP
  // infeasible, through the whole engine (options as a scenario file's controller.hand_speed_cap).
  Scenario s = testing::BaxterLiftScenario();
  s.duration = 0.5;
  s.controller.SetParameter("hand_speed_cap", 0.01);
  Simulator sim(s);
  ASSERT_TRUE(sim.Run().completed);
  const RunSummary summary = Summarise(sim);
  ASSERT_FALSE(summary.top_binding_rows.empty());
  ASSERT_FALSE(summary.top_conflict_rows.empty());
  bool cap = false;
  for (const auto& t : summary.top_conflict_rows) cap = cap || t.row.rfind("hand speed", 0) == 0;
  EXPECT_TRUE(cap) << summary.top_conflict_rows.front().row;
  EXPECT_GT(summary.infeasible_ticks, 0);
  ASSERT_LE(summary.top_binding_rows.size(), static_cast<std::size_t>(RunSummary::kMaxListedRows));
  for (std::size_t i = 0; i < summary.top_binding_rows.size(); ++i) {
    const RunSummary::RowTally& t = summary.top_binding_rows[i];
    if (i > 0) {
      EXPECT_LE(t.ticks, summary.top_binding_rows[i - 1].ticks);
    }
    int ticks = 0;
    for (const TickRecord& k : sim.result().ticks) {
      const std::string joined =
          ";" + JoinRowNames(sim.controller(), k.diagnostics.qp_binding) + ";";
      ticks += joined.find(";" + t.row + ";") != std::string::npos;
    }
    EXPECT_EQ(ticks, t.ticks) << t.row;
  }
}

// "Joint at limit" events: recomputed from the records independently, they must be the
// simulator's list exactly (time, joint, side). A 4 rad twist of the hand drives the wrist into
// its damper zone; on the kinematic plant the damper keeps every joint inside its limits, so
// there is no breach.
TEST(JointLimitEventTest, ZoneEntriesMatchTheRecords) {
  Scenario s = testing::BaxterLiftScenario();
  s.path.waypoints[0].rotation = Eigen::Vector3d(0.0, 0.0, 4.0);
  s.duration = 4.5;
  Simulator sim(s);
  const SimulationResult& r = sim.Run();
  ASSERT_TRUE(r.completed);
  const double zone = sim.controller().options().joint_damper.influence;
  const int n = sim.chain().num_joints();
  std::vector<int> side(static_cast<std::size_t>(n), 0);
  std::vector<JointLimitEvent> expected;
  for (const TickRecord& t : r.ticks) {
    bool entered = false;
    for (int i = 0; i < n; ++i) {
      const double lo = t.q[i] - sim.chain().lower_limits()[i];
      const double hi = sim.chain().upper_limits()[i] - t.q[i];
      const int now = lo < zone && lo <= hi ? -1 : (hi < zone && hi < lo ? +1 : 0);
      if (now != 0 && now != side[static_cast<std::size_t>(i)]) {
        JointLimitEvent e;
        e.t = t.t;
        e.joint = i;
        e.side = now;
        expected.push_back(e);
        entered = true;
      }
      side[static_cast<std::size_t>(i)] = now;
    }
    EXPECT_EQ((t.events & kEventJointLimitZone) != 0, entered) << "t = " << t.t;
    EXPECT_EQ(t.events & kEventJointLimitBreach, 0u) << "t = " << t.t;
  }
  ASSERT_FALSE(expected.empty()) << "the twist did not reach a limit zone: the test proves nothing";
  std::vector<JointLimitEvent> got;
  for (const JointLimitEvent& e : r.joint_events) {
    if (e.kind == JointLimitEvent::kEnteredZone) got.push_back(e);
  }
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].t, expected[k].t);
    EXPECT_EQ(got[k].joint, expected[k].joint);
    EXPECT_EQ(got[k].side, expected[k].side);
  }
  EXPECT_EQ(r.joint_zone_entries, static_cast<int>(expected.size()));
  EXPECT_EQ(r.joint_breaches, 0);
  const RunSummary summary = Summarise(sim);
  EXPECT_EQ(summary.joint_zone_entries, static_cast<int>(expected.size()));
  const std::string json = SummaryJson(summary);
  EXPECT_NE(json.find("\"joint_zone_entries\": " + std::to_string(expected.size())),
            std::string::npos);
  EXPECT_NE(json.find("\"event\": \"entered_zone\""), std::string::npos);
}

// A breach of a URDF limit is an event: a rigid arm without servo torque (ServoMode::kZeroTorque,
// the limit of a servo too weak to brake) falls under gravity through its limits (measured: the
// elbow e1 through its lower one at 0.33 s, the shoulder s1 through its upper one at 0.39 s)
// while the controller commands it back. Every tick whose dense check saw a joint beyond its
// limit carries the event bit, the deepest breach is the dense check's worst margin, and each
// breach follows that joint's entry into its zone on the same side.
TEST(JointLimitEventTest, BreachByAWeakServoIsAnEventNotCommanded) {
  Scenario s = testing::BaxterLiftScenario(plant::PlantKind::kRigid);
  s.path.waypoints.clear();
  s.plant_options.servo = plant::ServoMode::kZeroTorque;
  s.duration = 1.0;
  Simulator sim(s);
  const SimulationResult& r = sim.Run();
  ASSERT_GT(r.joint_breaches, 0) << "the arm did not reach a limit: the test proves nothing";
  double worst = 0.0;
  for (const TickRecord& t : r.ticks) {
    EXPECT_EQ((t.events & kEventJointLimitBreach) != 0, t.dense_min_joint_margin < 0.0)
        << "t = " << t.t;
    worst = std::max(worst, -t.dense_min_joint_margin);
  }
  EXPECT_DOUBLE_EQ(r.max_joint_breach, worst);
  for (std::size_t k = 0; k < r.joint_events.size(); ++k) {
    const JointLimitEvent& e = r.joint_events[k];
    if (e.kind != JointLimitEvent::kBreach) continue;
    EXPECT_LT(e.margin, 0.0);
    bool entered = false;
    for (std::size_t j = 0; j < k; ++j) {
      const JointLimitEvent& z = r.joint_events[j];
      entered = entered || (z.kind == JointLimitEvent::kEnteredZone && z.joint == e.joint &&
                            z.side == e.side && z.t <= e.t);
    }
    EXPECT_TRUE(entered) << "breach of joint " << e.joint << " at t = " << e.t;
  }
  // None of them is the command's: the damper commands every joint back inside.
  int breaches = 0;
  for (const JointLimitEvent& e : r.joint_events) {
    if (e.kind != JointLimitEvent::kBreach) continue;
    ++breaches;
    EXPECT_FALSE(e.commanded) << "joint " << e.joint << " at t = " << e.t;
  }
  EXPECT_EQ(breaches, r.joint_breaches);
  EXPECT_EQ(r.commanded_joint_breaches, 0);
  const RunSummary summary = Summarise(sim);
  EXPECT_EQ(summary.joint_limit_breaches, r.joint_breaches);
  EXPECT_NE(SummaryJson(summary).find("\"event\": \"breach\""), std::string::npos);
}

}  // namespace
}  // namespace reflex::engine
