#pragma once

/// @file
/// The reflex-qp replay format: one QpProblem per plain-text file, readable by a person and by
/// other tools (one number per field, rows on lines), so that a tick's QP can be saved, replayed
/// with reflex_qp_replay and compared across solvers.
///
/// Grammar (line oriented; `#` starts a comment that runs to the end of the line; blank lines
/// and leading/trailing blanks are ignored anywhere):
///
///     reflex-qp 1          header: magic word and format version (only 1 exists)
///     n <int>              number of variables, ≥ 1
///     m <int>              number of rows of A, ≥ 0
///     H                    then n lines of n numbers
///     g                    then 1 line of n numbers
///     A                    then m lines of n numbers (no line if m = 0)
///     lbA                  then 1 line of m numbers (no line if m = 0)
///     ubA                  likewise
///     lb                   then 1 line of n numbers
///     ub                   likewise
///
/// The blocks come in exactly this order, each name alone on its line, numbers separated by
/// blanks. Numbers are decimal floating point with an optional sign and exponent (`1`, `-2.5`,
/// `3e-7`), read independently of the locale, plus `inf`, `-inf`, `+inf` and `nan` (NaN is
/// accepted so that a tick with bad input can be replayed; the solver then reports
/// kInvalidInput). WriteQpFile writes every number with 17 significant digits (the %.17g
/// format, locale independent), which round-trips every double exactly. The reader checks syntax
/// and sizes only, not the meaning (lb ≤ ub, symmetry): QpProblem::Validate and the solver do that.
///
/// Example (Nocedal & Wright, Example 16.4):
///
///     reflex-qp 1
///     n 2
///     m 3
///     H
///     2 0
///     0 2
///     g
///     -2 -5
///     A
///     1 -2
///     -1 -2
///     -1 2
///     lbA
///     -2 -6 -2
///     ubA
///     inf inf inf
///     lb
///     0 0
///     ub
///     inf inf

#include <string>

#include "ik/qp/qp_problem.h"

namespace reflex::engine {

/// Writes @p problem to @p path in the reflex-qp format. The text goes to a temporary file in
/// the same folder first, which is then renamed over @p path, so a reader never sees a
/// half-written file.
/// @throws std::exception if the problem's sizes are inconsistent (reflex::InputError) or the
///   file cannot be written.
void WriteQpFile(const std::string& path, const ik::qp::QpProblem& problem);

/// Reads a reflex-qp file.
/// @throws std::exception (reflex::InputError) if the file cannot be opened or is malformed,
///   with a message `<path>:<line>: error: <what was found> (expected <what was expected>)`.
ik::qp::QpProblem ReadQpFile(const std::string& path);

/// Parses reflex-qp text; @p name stands for the file name in error messages.
/// @throws std::exception (reflex::InputError) as ReadQpFile.
ik::qp::QpProblem ParseQpText(const std::string& text, const std::string& name);

/// The reflex-qp text of @p problem (what WriteQpFile writes).
/// @throws std::exception (reflex::InputError) if the problem's sizes are inconsistent.
std::string FormatQpText(const ik::qp::QpProblem& problem);

}  // namespace reflex::engine
