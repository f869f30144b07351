#pragma once

/// @file
/// Reads a scenario file (YAML, scenarios/*.yaml) into engine::Scenario structs: it validates the
/// whole file before anything runs and expands its sweeps into one Scenario per run; and writes a
/// resolved run back out (DumpScenario, `reflex run --dump-config`).
///
/// Parts: scenarios/loader/reader.h (the YAML reader with positions, typed reads, hostile-input
/// bounds), one reader per schema section in scenario_loader.cc, scenarios/loader/sweeps.h (sweep
/// expansion and run names), scenarios/loader/registry.h (motion laws, plants, faults and presets
/// by name, each with doc, keys, reader and writer) and scenarios/loader/writer.cc.
///
/// Errors. Every problem throws one exception whose message has the form
///   `FILE:LINE:COL: error: KEY.PATH: what was found; expected …`
/// with the 1-based line and column of the offending key or value (from yaml-cpp's marks) and the
/// dotted key path (list items as `obstacles[1].radius`, one value of a sweep as
/// `controller.alpha[2]`; errors found while building a later run of a sweep end with
/// `[run NAME]`). It reports YAML syntax errors, unknown keys (with the keys allowed there and the
/// nearest one by edit distance), duplicate keys, wrong types (numbers and booleans must be plain
/// scalars: `"5"` is a string), missing required keys, out-of-range or non-finite values (.nan,
/// .inf, overflowing literals; only controller.joint_damper.max_acceleration accepts .inf),
/// missing files, initial joint angles outside the URDF limits (and initial velocities beyond
/// them), unknown joints and links, a manipulability reference for another chain, and the first
/// message of ik::ControllerOptions::IsValid(), the one home of the controller's ranges (through
/// engine::Simulator::Check(), at the key of the field it names: controller.alpha,
/// controller.relaxation, ...), and of the obstacles' own validation (at the obstacle). The loader
/// never lets another exception type escape: yaml-cpp's and the standard library's are converted.
/// Hostile input is bounded: at most 4 MiB of text, 100 nested brackets, block content within 400
/// columns, 10000 items per list, 1e6 values read over all runs (aliases cannot multiply work).
///
/// Limits of the Simulator. Every run is also checked by engine::Simulator::Check(), the very
/// checks of the Simulator's constructor (engine/limits.h: duration of at least one tick and at
/// most engine::kMaxTicks, safety_substeps in [10, 1000], at most 4096 obstacles, none within d_s
/// of the arm at t = 0, waypoints within 1000 m and 1000 rad and a reference finite over the
/// whole duration, the plant's options): its engine::ScenarioError names the key, which the
/// loader reports at that key's line and column. So a scenario that loads, runs.
///
/// Schema notes (every key is optional unless said, with the struct's default):
/// robot.urdf, robot.manipulability_reference, initial.q and duration are required; the chain is
/// taken from the whole URDF model (world::LoadRobotModel + world::ExtractChain), which also
/// checks robot.fixed_joints (joints off the chain with a position, inside their limits) and an
/// intruder's target link. Every obstacle needs name (unique), radius and motion.type, and every
/// parameter of its motion law except t0, phase and interpolation (default linear). A waypoint
/// needs time and exactly one of offset or position. A fault needs type; obstacle_jump needs
/// obstacle and offset and takes no ticks, the other types take no obstacle or offset.
/// controller.relaxation.t_final defaults to the last waypoint's time, or duration without
/// waypoints. output.frame_times must lie in [0, duration]; name must be a file-name-safe
/// identifier ([A-Za-z0-9_.-]). `run` names the single run of a file without sweeps (default
/// "default"; refused with sweeps). `report` (claims and metric thresholds) is read by the suite
/// report, not by the loader: it is accepted and ignored here.
///
/// Sweeps. Any scalar field may hold a list of values instead (`alpha: [0, 1000, 5000]`); a
/// vector field (q, offset, centre, …) is swept by a list of vectors, and `positions` of a
/// waypoint motion by a list of position lists. The structural keys (name, title, description,
/// family, sweep, motion.type, faults[].type, faults[].obstacle, obstacles[].name) cannot be
/// swept. With `sweep: product` (the default) the runs are every combination, the first swept
/// field in file order varying slowest; with `sweep: zip` every swept list must have the same
/// length and run i takes the i-th value of each. At most kMaxRuns runs.
///
/// Run names (engine::Scenario::run) join one `KEY_VALUE` part per swept field, in file order,
/// with '-': "alpha_5000-epsilon_1". KEY is the leaf key (the full dotted path if two swept
/// fields share a leaf key); VALUE is the value as written, made filesystem-safe ('-' becomes
/// 'm', '+' 'p', other characters outside [A-Za-z0-9._] '_'; the values of one sweep must differ,
/// and a name that sanitising made equal to an earlier one gets a suffix "_2", "_3", …). Booleans
/// read KEY_on / KEY_off, and a swept `enabled` is named after its parent ("relaxation_on").
/// Vectors of up to four numbers join them with '_' ("offset_0_0_0.2"); longer vectors and position
/// lists use the 1-based index of the value in the sweep ("q_2"). A file without sweeps has one
/// run, "default".

#include <string>
#include <vector>

#include "engine/scenario.h"

namespace reflex::scenarios {

/// The largest number of runs one scenario file may expand into.
inline constexpr int kMaxRuns = 256;

/// Parses a scenario file, validates it completely, and expands its sweeps into one Scenario per
/// run. Relative paths in the file (robot.urdf, robot.manipulability_reference) are resolved
/// against the file's folder.
/// @throws std::exception (reflex::InputError) in the form described in the file comment;
/// reflex::ModelError with the same `FILE:LINE:COL: error: robot.urdf:` prefix if the URDF
/// cannot be used.
std::vector<engine::Scenario> LoadScenarioFile(const std::string& path);

/// LoadScenarioFile on text held in memory (used by the fuzz target): relative paths resolve
/// against `base_dir`, and `source_name` stands for the file in messages, in Scenario::source
/// and (its stem) as the default Scenario::name.
/// @throws std::exception as LoadScenarioFile.
std::vector<engine::Scenario> LoadScenarioFromString(const std::string& text,
                                                     const std::string& source_name,
                                                     const std::string& base_dir);

/// One resolved run as a scenario file (`reflex run --dump-config`): every key the loader reads,
/// defaults filled in (controller.preset and every controller option, relaxation.t_final, the
/// plant's and the output's options), `run: NAME` for the run's name, and file paths relative to
/// `folder`, the folder the text is written to (as the loader resolves them: a dump moved with its
/// assets still loads, and no absolute path of the machine is written). Loading the text from
/// `folder` gives the same run (tests/scenarios/dump_config_test.cc) and dumping that again gives
/// the same bytes.
/// Obstacles built in code dump too (their laws describe themselves:
/// world::collision::MotionLaw::Describe()).
/// @throws std::exception (reflex::InputError) for a run without a manipulability reference file
/// (m_max set by code).
std::string DumpScenario(const engine::Scenario& scenario, const std::string& folder);

}  // namespace reflex::scenarios
