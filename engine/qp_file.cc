#include "engine/qp_file.h"

#include <cctype>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <vector>

#include "ik/errors.h"
#include "world/atomic_file.h"

namespace reflex::engine {
namespace {

constexpr int kMaxSize = 100000;  // refuse absurd sizes before allocating

struct Line {
  int number = 0;                       // 1-based line number in the file
  std::string text;                     // without comment and surrounding blanks
  std::vector<std::string_view> words;  // views into text
};

std::vector<Line> SplitLines(const std::string& text, int* end_line) {
  std::vector<Line> lines;
  int number = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++number;
    std::string raw = text.substr(start, end - start);
    const std::size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.resize(hash);
    const std::size_t first = raw.find_first_not_of(" \t\r\f\v");
    if (first != std::string::npos) {
      const std::size_t last = raw.find_last_not_of(" \t\r\f\v");
      Line line;
      line.number = number;
      line.text = raw.substr(first, last - first + 1);
      lines.push_back(std::move(line));
    }
    if (end == text.size()) break;
    start = end + 1;
  }
  // Split words only now: the strings no longer move.
  for (Line& line : lines) {
    std::string_view rest(line.text);
    while (!rest.empty()) {
      const std::size_t b = rest.find_first_not_of(" \t\r\f\v");
      if (b == std::string_view::npos) break;
      rest.remove_prefix(b);
      const std::size_t e = std::min(rest.find_first_of(" \t\r\f\v"), rest.size());
      line.words.push_back(rest.substr(0, e));
      rest.remove_prefix(e);
    }
  }
  // The last line of the file (a final newline does not start a new line).
  *end_line = number - (!text.empty() && text.back() == '\n' ? 1 : 0);
  if (*end_line < 1) *end_line = 1;
  return lines;
}

bool ParseDouble(std::string_view word, double* value) {
  if (word.size() > 1 && word[0] == '+' && word[1] != '+' && word[1] != '-') {
    word.remove_prefix(1);
  }
  const char* first = word.data();
  const char* last = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(first, last, *value, std::chars_format::general);
  return ec == std::errc() && ptr == last;
}

bool ParseInt(std::string_view word, int* value) {
  const char* last = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(word.data(), last, *value);
  return ec == std::errc() && ptr == last;
}

class Parser {
 public:
  Parser(const std::string& text, std::string name) : name_(std::move(name)) {
    lines_ = SplitLines(text, &end_line_);
  }

  ik::qp::QpProblem Parse() {
    ReadHeader();
    const int n = ReadSize("n", 1);
    const int m = ReadSize("m", 0);
    ik::qp::QpProblem p;
    p.Resize(0, 0);
    ReadMatrix("H", n, n, &p.H);
    ReadVector("g", n, &p.g);
    ReadMatrix("A", m, n, &p.A);
    ReadVector("lbA", m, &p.lbA);
    ReadVector("ubA", m, &p.ubA);
    ReadVector("lb", n, &p.lb);
    ReadVector("ub", n, &p.ub);
    if (next_ < lines_.size()) {
      Fail(lines_[next_].number, "found '" + lines_[next_].text + "' after block 'ub'",
           "end of file");
    }
    return p;
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& found, const std::string& expected) const {
    throw InputError(name_ + ":" + std::to_string(line) + ": error: " + found + " (expected " +
                     expected + ")");
  }

  // The next non-blank line, or a failure naming what was expected there.
  const Line& Next(const std::string& expected) {
    if (next_ >= lines_.size()) Fail(end_line_, "found end of file", expected);
    return lines_[next_++];
  }

  void ReadHeader() {
    const std::string expected = "header 'reflex-qp 1'";
    const Line& line = Next(expected);
    if (line.words.size() != 2 || line.words[0] != "reflex-qp") {
      Fail(line.number, "found '" + line.text + "'", expected);
    }
    if (line.words[1] != "1") {
      Fail(line.number, "found unsupported format version '" + std::string(line.words[1]) + "'",
           expected);
    }
  }

  int ReadSize(const char* key, int min) {
    const std::string expected = std::string("'") + key + " <integer>' with " +
                                 std::to_string(min) + " <= integer <= " + std::to_string(kMaxSize);
    const Line& line = Next(expected);
    int value = 0;
    if (line.words.size() != 2 || line.words[0] != key || !ParseInt(line.words[1], &value) ||
        value < min || value > kMaxSize) {
      Fail(line.number, "found '" + line.text + "'", expected);
    }
    return value;
  }

  void ReadBlockName(const char* name) {
    const std::string expected = std::string("block name '") + name + "'";
    const Line& line = Next(expected);
    if (line.words.size() != 1 || line.words[0] != name) {
      Fail(line.number, "found '" + line.text + "'", expected);
    }
  }

  // One data line of `count` numbers, the `row`-th (0-based) of block `name`.
  void ReadNumbers(const char* name, int row, int rows, int count, double* out, int stride) {
    const std::string what = std::to_string(count) + (count == 1 ? " number" : " numbers");
    const std::string expected =
        rows == 1 ? "1 line of " + what + " in block '" + name + "'"
                  : std::to_string(rows) + " lines of " + what + " in block '" + name + "'";
    const Line& line = Next(expected);
    for (const std::string_view word : line.words) {
      double ignored = 0.0;
      if (!ParseDouble(word, &ignored)) {
        if (line.words.size() == 1) Fail(line.number, "found '" + line.text + "'", expected);
        Fail(line.number, "found '" + std::string(word) + "' in block '" + name + "'",
             "a number, inf, -inf or nan");
      }
    }
    if (static_cast<int>(line.words.size()) != count) {
      Fail(line.number,
           "found " + std::to_string(line.words.size()) + " numbers on line " +
               std::to_string(row + 1) + " of block '" + name + "'",
           what);
    }
    for (int j = 0; j < count; ++j) ParseDouble(line.words[j], &out[j * stride]);
  }

  // The matrix grows by one row per line read, so sizes in the header larger than the text
  // (n and m up to kMaxSize, an n x n H of 80 GB) fail on the missing line, not in the allocator.
  void ReadMatrix(const char* name, int rows, int cols, Eigen::MatrixXd* M) {
    ReadBlockName(name);
    std::vector<double> values;  // row-major
    for (int i = 0; i < rows; ++i) {
      values.resize(values.size() + static_cast<std::size_t>(cols));
      ReadNumbers(name, i, rows, cols, values.data() + static_cast<std::size_t>(i) * cols, 1);
    }
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    *M = Eigen::Map<const RowMajor>(values.data(), rows, cols);
  }

  void ReadVector(const char* name, int size, Eigen::VectorXd* v) {
    ReadBlockName(name);
    v->resize(size);
    if (size > 0) ReadNumbers(name, 0, 1, size, v->data(), 1);
  }

  std::string name_;
  std::vector<Line> lines_;
  std::size_t next_ = 0;
  int end_line_ = 1;
};

void AppendNumber(double value, std::string* out) {
  char buffer[64];
  const auto [ptr, ec] =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, 17);
  if (ec != std::errc()) throw std::logic_error("to_chars failed");  // cannot happen: 64 chars
  out->append(buffer, ptr);
}

void CheckSizes(const ik::qp::QpProblem& p) {
  const Eigen::Index n = p.g.size();
  const Eigen::Index m = p.lbA.size();
  if (n < 1 || p.H.rows() != n || p.H.cols() != n || p.A.rows() != m || p.A.cols() != n ||
      p.ubA.size() != m || p.lb.size() != n || p.ub.size() != n) {
    throw InputError("WriteQpFile: inconsistent problem sizes (n = " + std::to_string(n) +
                     " from g, m = " + std::to_string(m) +
                     " from lbA; expected H n x n, A m x n, ubA m, lb and ub n, n >= 1)");
  }
}

}  // namespace

std::string FormatQpText(const ik::qp::QpProblem& problem) {
  CheckSizes(problem);
  const int n = problem.num_vars();
  const int m = problem.num_rows();
  std::string out;
  out.reserve(static_cast<std::size_t>(25 * (n + 4) * (n + m + 4)));
  out += "reflex-qp 1\n";
  out += "# min 1/2 x'Hx + g'x  subject to  lbA <= A x <= ubA,  lb <= x <= ub\n";
  out += "n " + std::to_string(n) + "\n";
  out += "m " + std::to_string(m) + "\n";
  auto row = [&out](const auto& values, Eigen::Index count) {
    for (Eigen::Index j = 0; j < count; ++j) {
      if (j > 0) out += ' ';
      AppendNumber(values(j), &out);
    }
    out += '\n';
  };
  out += "H\n";
  for (int i = 0; i < n; ++i) row(problem.H.row(i), n);
  out += "g\n";
  row(problem.g, n);
  out += "A\n";
  for (int i = 0; i < m; ++i) row(problem.A.row(i), n);
  out += "lbA\n";
  if (m > 0) row(problem.lbA, m);
  out += "ubA\n";
  if (m > 0) row(problem.ubA, m);
  out += "lb\n";
  row(problem.lb, n);
  out += "ub\n";
  row(problem.ub, n);
  return out;
}

ik::qp::QpProblem ParseQpText(const std::string& text, const std::string& name) {
  return Parser(text, name).Parse();
}

void WriteQpFile(const std::string& path, const ik::qp::QpProblem& problem) {
  world::WriteFileAtomically(path, FormatQpText(problem));
}

ik::qp::QpProblem ReadQpFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path + ": error: is a directory (expected a reflex-qp file)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path + ": error: cannot open file (expected a readable reflex-qp file)");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path + ": error: cannot read file (expected a readable file)");
  return ParseQpText(buffer.str(), path);
}

}  // namespace reflex::engine
