// reflex_track: the controller alone on the paper's first path (a cubic vertical move of the
// left hand), closed on the ideal kinematic plant, for a list of α. Writes a time series per α,
// a summary table, and optionally every tick's QP in the replay format (--dump-qp DIR).
// The full scenario suite (Bullet obstacles, dynamic plants) supersedes it.

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "engine/qp_file.h"
#include "ik/ik_controller.h"
#include "scenarios/cli_util.h"
#include "world/manipulability_reference.h"
#include "world/urdf_loader.h"

namespace {

constexpr const char* kUsage =
    R"(usage: reflex_track --urdf FILE --reference FILE --out DIR [--dump-qp DIR] [--alpha A,...]

Runs the IK controller on a 0.2 m vertical cubic path of the left hand (4 s, from the pose
q0 = (0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2)) on the ideal kinematic plant, once per alpha
(default 0,1000,5000,25000), and writes DIR/track_alpha_<A>.csv (t, q, qdot, m, m/m_max,
position and orientation error, fallback, QP iterations) and DIR/track_summary.md.
--dump-qp DIR also writes every tick's QP of the first alpha as DIR/tick_<k>.qp, to replay with
reflex_qp_replay.
)";

std::vector<double> ParseList(const std::string& text) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !std::isfinite(v) || v < 0) {
      throw reflex::InputError("--alpha " + text +
                               ": expected non-negative numbers separated by ,");
    }
    values.push_back(v);
  }
  if (values.empty()) throw reflex::InputError("--alpha: give at least one value");
  return values;
}

}  // namespace

int main(int argc, char** argv) {
  return reflex::cli::RunMain([&]() -> int {
    std::string urdf, reference, out, dump;
    std::vector<double> alphas = {0, 1000, 5000, 25000};
    std::map<std::string, std::string> flags;
    if (!reflex::cli::ParseFlags(argc, argv, kUsage,
                                 {"urdf", "reference", "out", "dump-qp", "alpha"}, &flags)) {
      return 0;
    }
    urdf = flags["urdf"];
    reference = flags["reference"];
    out = flags["out"];
    dump = flags["dump-qp"];
    if (flags.count("alpha")) alphas = ParseList(flags["alpha"]);
    if (urdf.empty() || reference.empty() || out.empty()) {
      throw reflex::InputError("--urdf, --reference and --out are required (see --help)");
    }
    const auto ref = reflex::world::ReadManipulabilityReference(reference);
    const reflex::ik::KinematicChain chain(
        reflex::world::LoadChainFromUrdf(urdf, ref.base_link, ref.tip_link));
    if (chain.num_joints() != 7) throw reflex::InputError(urdf + ": expected a 7-joint arm");
    const double m_max = ref.Find("all").m_max;
    reflex::cli::PrepareOutputDir(out);
    if (!dump.empty()) reflex::cli::PrepareOutputDir(dump);

    Eigen::VectorXd q0(7);
    q0 << 0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2;
    reflex::ik::KinematicsData data = chain.MakeData();
    chain.ForwardKinematics(q0, &data);
    const Eigen::Isometry3d X0 = data.X_BT;
    const double duration = 4.0, lift = 0.2, T = 0.01;

    std::ostringstream summary;
    summary << "# Tracking the vertical cubic path (kinematic plant)\n\n"
            << "| alpha | max m/m_max | mean m/m_max | final m/m_max | max position error [m] | "
               "fallback ticks |\n|---|---|---|---|---|---|\n";
    for (size_t a = 0; a < alphas.size(); ++a) {
      reflex::ik::ControllerOptions options;
      options.alpha = alphas[a];
      options.m_max = m_max;
      reflex::ik::IkController controller(chain, options);
      Eigen::VectorXd q = q0;
      std::ostringstream csv;
      csv.precision(9);
      csv << "t";
      for (int i = 0; i < 7; ++i) csv << ",q" << i;
      for (int i = 0; i < 7; ++i) csv << ",qdot" << i;
      csv << ",m,m_normalised,position_error,orientation_error,fallback,qp_iterations\n";
      double max_mn = 0, sum_mn = 0, max_err = 0, last_mn = 0;
      int fallbacks = 0, ticks = 0;
      for (int k = 0; k * T <= duration + 1.0 + 1e-9; ++k, ++ticks) {
        const double t = k * T;
        const double u = std::min(t / duration, 1.0);
        reflex::ik::TipReference r;
        r.X_BT = X0;
        r.X_BT.translation().z() += lift * (3 * u * u - 2 * u * u * u);
        r.V[2] = t < duration ? lift * (6 * u - 6 * u * u) / duration : 0.0;
        const auto& cmd = controller.Tick(t, q, r, nullptr, 0);
        const auto& d = controller.diagnostics();
        if (!dump.empty() && a == 0) {
          char name[64];
          std::snprintf(name, sizeof(name), "tick_%05d.qp", k);
          reflex::engine::WriteQpFile((std::filesystem::path(dump) / name).string(),
                                      controller.last_problem());
        }
        csv << t;
        for (int i = 0; i < 7; ++i) csv << "," << q[i];
        for (int i = 0; i < 7; ++i) csv << "," << cmd[i];
        csv << "," << d.m << "," << d.m_normalised << "," << d.position_error << ","
            << d.orientation_error << "," << reflex::ik::ToString(d.fallback) << "," << d.iterations
            << "\n";
        max_mn = std::max(max_mn, d.m_normalised);
        sum_mn += d.m_normalised;
        last_mn = d.m_normalised;
        max_err = std::max(max_err, d.position_error);
        if (d.fallback != reflex::ik::Fallback::kNone) ++fallbacks;
        q += T * cmd;
      }
      char name[64];
      std::snprintf(name, sizeof(name), "track_alpha_%g.csv", alphas[a]);
      reflex::cli::WriteTextAtomically(std::filesystem::path(out) / name, csv.str());
      char row[256];
      std::snprintf(row, sizeof(row), "| %g | %.4f | %.4f | %.4f | %.2e | %d |\n", alphas[a],
                    max_mn, sum_mn / ticks, last_mn, max_err, fallbacks);
      summary << row;
    }
    reflex::cli::WriteTextAtomically(std::filesystem::path(out) / "track_summary.md",
                                     summary.str());
    std::fputs(summary.str().c_str(), stdout);
    std::printf("\nwrote %s\n", (std::filesystem::path(out) / "track_summary.md").c_str());
    return 0;
  });
}
