#pragma once

/// @file
/// Pictures of a run: the world state at a tick turned into a render::Scene (the robot at its
/// measured joint angles, the obstacles with their d_i and d_s shells, the reference and actual
/// hand paths up to that tick, the closest-point segments coloured by distance, a caption), and
/// the key frames, film strip and side-by-side comparisons a scenario asks for.

#include <string>
#include <vector>

#include "engine/simulator.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/scene.h"

namespace reflex::scenarios {

/// The scene at tick k of a finished run.
render::Scene BuildScene(const engine::Simulator& simulator, int k, const std::string& caption);

/// One named picture of a run.
struct Frame {
  std::string name;  ///< File stem, e.g. "frame_start".
  std::string what;  ///< One line for the report, e.g. "start (t = 0 s)".
  int tick = 0;
};

/// The key frames a run's OutputSpec asks for: start, end, minimum distance (if there are
/// obstacles), minimum m, and any extra times.
std::vector<Frame> KeyFrames(const engine::Simulator& simulator);

/// What a run's camera frames, from the robot model and the run's records: the geometry of the
/// chain's links and of the links fixed to its base (for Baxter the torso and pedestal, not the
/// other arm or the head) at the first and the last tick, the hand's reference path, and the
/// obstacles while they are within the influence distance d_i of the arm, with a 0.1 m margin.
/// So the camera follows the robot and the task, with nothing of Baxter's built in.
render::Framing RunFraming(const engine::Simulator& simulator);

/// Renders tick k with the run's camera (its preset, RunFraming) and size.
render::Image RenderTick(render::Renderer* renderer, const engine::Simulator& simulator, int k,
                         int width, int height, const std::string& caption);

/// Places images side by side (same height) with a gap of `gap` white pixels.
render::Image SideBySide(const std::vector<render::Image>& images, int gap = 8);

/// A camera for comparing two scenes of the same robot (Figs. 7 and 13): it looks at the shapes
/// that moved between them (the same shape index and name, posed more than 5 mm apart; all robot
/// shapes when none moved) from whichever of six directions (front, left, three-quarter, above
/// front, …) shows the most of their displacements across the image (the sum of their squared
/// components perpendicular to the view), close enough that those shapes
/// and a 0.45 m margin fill the view.
render::Camera ComparisonCamera(const render::Scene& a, const render::Scene& b, int width,
                                int height);

/// `solid` with the shapes of `ghost` that moved (as in ComparisonCamera) added translucent and
/// tinted blue, so that both configurations show in one picture. Keeps solid's caption.
render::Scene GhostOverlay(const render::Scene& solid, const render::Scene& ghost);

/// A run in words for a caption: "paper_s1_obstacle: α = 5000, with the distance constraint,
/// paper preset" (the order, relaxation, constraint and self-collision rows only when they apply).
std::string RunInWords(const engine::Scenario& scenario);

/// The caption of tick k: scenario/run, t, m / m_max, minimum distance.
std::string Caption(const engine::Simulator& simulator, int k);

}  // namespace reflex::scenarios
