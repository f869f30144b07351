#pragma once

/// @file
/// A run's record for merging: every run folder gets `record.yaml` (kRunRecord), the part of its
/// RunOutcome that the suite report uses, numbers with 17 significant digits (exact): the
/// scenario file (absolute path and a hash of its bytes) and the run's name, its outcome, its
/// RunSummary, its wall times (tick, solve, phases: like timing.json, not deterministic), the
/// series the claims and sweep plots use (RunSeries), its plots, key frames, video and notes.
/// `reflex report DIR...` reads the records of run folders written anywhere (other machines,
/// the shards of `reflex run --shard K/N`) and writes the same summary.md and report.html that
/// `reflex run` writes for the same runs made locally (the timings aside).

#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/runner.h"

namespace reflex::scenarios {

/// The text of record.yaml for a finished run.
std::string RunRecordYaml(const RunOutcome& outcome);

/// The runs of the output folders `dirs` (each DIR/<scenario>/<run>/record.yaml), with their
/// scenarios loaded again from their files, in the order `reflex run` gives them for the sorted
/// files (by scenario file path, then in the file's expansion order); each outcome's `dir` is its
/// folder in `dirs`.
/// @throws reflex::InputError naming the file and the fix for: a folder without any run record,
///   a malformed record, a scenario file that is missing or changed since the run (its hash), a
///   run the file no longer expands to, the same run in two folders.
std::vector<RunOutcome> ReadRunFolders(const std::vector<std::filesystem::path>& dirs);

/// `reflex report DIR... [--out OUT] [--no-images] [--no-plots]`: ReadRunFolders, copies every
/// run folder that is not already in OUT into OUT/<scenario>/<run> (replacing the folder there),
/// then writes the sweep plots, the paper's figures, summary.md and report.html into OUT.
/// Returns the exit status (0; 1 if a merged run failed).
/// @throws InputError (exit 2) as ReadRunFolders, OutputError (exit 3) if OUT cannot be written.
int MergeReport(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
                bool images, bool plots, bool quiet);

/// FNV-1a (64 bits) of a file's bytes, as 16 hex digits; "" if it cannot be read.
std::string FileHash(const std::filesystem::path& file);

}  // namespace reflex::scenarios
