// reflex_kinematics_report: the forward kinematics of the hand and the manipulability of a chain
// at named poses, with the stored maximum-manipulability estimate, as Markdown and JSON.

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "ik/manipulability.h"
#include "scenarios/cli_util.h"
#include "world/manipulability_reference.h"
#include "world/named_poses.h"
#include "world/urdf_loader.h"

namespace {

constexpr const char* kUsage =
    R"(usage: reflex_kinematics_report --urdf FILE --reference FILE [--poses FILE] --out DIR

Writes DIR/kinematics_report.md and DIR/kinematics_report.json: the pose of the tip and the
manipulability index (all rows, translation rows, and normalised by the stored maximum) at the
zero pose, at every pose of the poses file (if given) and at the pose of the maximum estimate.

options:
  --urdf FILE        robot description (required)
  --reference FILE   maximum-manipulability estimate written by reflex_max_manipulability
                     (required; it names the chain)
  --poses FILE       named poses of the robot (world/named_poses.h), e.g.
                     assets/panda/poses.yaml; each is checked against the chain
  --out DIR          output folder (created; must be writable)
  --help             this text
)";

struct NamedPose {
  std::string name;
  Eigen::VectorXd q;
};

std::string Vec(const Eigen::VectorXd& v, int precision = 6) {
  std::ostringstream s;
  s.precision(precision);
  s << "[";
  for (int i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << "]";
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  return reflex::scenarios::RunMain([&]() -> int {
    std::string urdf, reference, out;
    std::map<std::string, std::string> flags;
    if (!reflex::scenarios::ParseFlags(argc, argv, kUsage, {"urdf", "reference", "poses", "out"},
                                       &flags)) {
      return 0;
    }
    urdf = flags["urdf"];
    reference = flags["reference"];
    out = flags["out"];
    if (urdf.empty() || reference.empty() || out.empty()) {
      throw reflex::InputError("--urdf, --reference and --out are required (see --help)");
    }
    const auto ref = reflex::world::ReadManipulabilityReference(reference);
    const reflex::ik::ChainDescription description =
        reflex::world::LoadChainFromUrdf(urdf, ref.base_link, ref.tip_link);
    const reflex::ik::KinematicChain chain(description);
    const int n = chain.num_joints();
    const auto& best = ref.Find("all");
    if (static_cast<int>(best.q_best.size()) != n) {
      throw reflex::InputError(reference + ": error: q_best has " +
                               std::to_string(best.q_best.size()) + " entries, the chain " +
                               std::to_string(n) + "; regenerate it");
    }
    std::vector<NamedPose> poses;
    poses.push_back({"zero", Eigen::VectorXd::Zero(n)});
    if (flags.count("poses")) {
      if (flags["poses"].empty()) {
        throw reflex::InputError("--poses: found ''; expected a poses file, e.g. --poses " +
                                 std::string("assets/panda/poses.yaml"));
      }
      // Every pose is checked against the chain before anything is written.
      const reflex::world::NamedPoses named = reflex::world::ReadNamedPoses(flags["poses"]);
      for (const reflex::world::NamedPose& pose : named.poses) {
        poses.push_back({pose.name, reflex::world::PoseOnChain(named, pose, description)});
      }
    }
    poses.push_back({"max_estimate", Eigen::Map<const Eigen::VectorXd>(best.q_best.data(), n)});

    reflex::scenarios::PrepareOutputDir(out);
    reflex::ik::ManipulabilityEvaluator all(chain);
    reflex::ik::ManipulabilityEvaluator trans(chain,
                                              {reflex::ik::ManipulabilityRows::kTranslation});
    reflex::ik::KinematicsData data = chain.MakeData();
    std::ostringstream md, js;
    md << "# Kinematics report: " << ref.base_link << " -> " << ref.tip_link << "\n\n"
       << "Model: `" << std::filesystem::path(urdf).filename().string() << "`, " << n
       << " revolute joints. m = sqrt(det(J J^T)) of the 6-row geometric Jacobian at the tip; "
       << "m_t uses the 3 translation rows. Estimated maximum of m within the joint limits: **"
       << best.m_max << "** (" << ref.starts << " seeded starts, seed " << ref.seed << ").\n\n"
       << "| pose | q [rad] | tip position [m] | m | m / m_max | m_t |\n"
       << "|---|---|---|---|---|---|\n";
    js.precision(10);
    js << "{\n  \"base_link\": \"" << ref.base_link << "\",\n  \"tip_link\": \"" << ref.tip_link
       << "\",\n  \"m_max\": " << best.m_max << ",\n  \"poses\": [\n";
    for (size_t k = 0; k < poses.size(); ++k) {
      const auto& pose = poses[k];
      chain.ForwardKinematics(pose.q, &data);
      const Eigen::Vector3d p = data.X_BT.translation();
      const Eigen::Quaterniond quat(data.X_BT.linear());
      const double m = all.Value(pose.q);
      const double mt = trans.Value(pose.q);
      md << "| " << pose.name << " | " << Vec(pose.q, 4) << " | " << Vec(p) << " | " << m << " | "
         << m / best.m_max << " | " << mt << " |\n";
      js << "    {\"name\": \"" << pose.name << "\", \"q\": " << Vec(pose.q, 10)
         << ", \"position\": " << Vec(p, 10) << ", \"quaternion_xyzw\": "
         << Vec(Eigen::Vector4d(quat.x(), quat.y(), quat.z(), quat.w()), 10) << ", \"m\": " << m
         << ", \"m_normalised\": " << m / best.m_max << ", \"m_translation\": " << mt << "}"
         << (k + 1 < poses.size() ? "," : "") << "\n";
    }
    js << "  ]\n}\n";
    const std::filesystem::path dir(out);
    reflex::scenarios::WriteTextAtomically(dir / "kinematics_report.md", md.str());
    reflex::scenarios::WriteTextAtomically(dir / "kinematics_report.json", js.str());
    std::fputs(md.str().c_str(), stdout);
    std::printf("\nwrote %s and %s\n", (dir / "kinematics_report.md").c_str(),
                (dir / "kinematics_report.json").c_str());
    return 0;
  });
}
