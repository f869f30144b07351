#pragma once

/// @file
/// Headless rendering of a Scene (scene.h) through OSMesa, Mesa's off-screen OpenGL, with the
/// legacy fixed-function pipeline: two directional lights plus ambient, smooth normals,
/// tessellated round shapes, a floor grid, polylines, translucent shapes drawn after the opaque
/// ones (back to front), supersampling anti-aliasing and a caption drawn with FreeType (text.h).
///
/// Determinism: tessellation is fixed and nothing depends on time, so rendering the same scene
/// twice in one process on one machine gives identical bytes. Mesa's llvmpipe rasteriser (the
/// default OSMesa driver) bins triangles into tiles that each thread renders in submission order,
/// so the output does not depend on LP_NUM_THREADS; none of the environment is changed. Another
/// Mesa build or CPU (different LLVM code generation, softpipe via GALLIUM_DRIVER=softpipe) may
/// differ in the last bits of shading and in anti-aliased edge pixels, which is why the image
/// snapshots (tests/render) compare with a tolerance.
///
/// Threading: a Renderer makes its own OSMesa context current on the calling thread for the
/// duration of Render; use one Renderer per thread. Each Renderer loads its caption font (a
/// FreeType face over the font file read once per process) with its first caption and keeps it.

#include <memory>

#include <Eigen/Core>

#include "render/camera.h"
#include "render/image.h"
#include "render/scene.h"

namespace reflex::render {

/// Options of one Render call.
struct RenderOptions {
  /// Anti-aliasing: the frame is rendered at supersample x the output size and box-filtered
  /// down. In [1, 4]; 1 disables anti-aliasing.
  int supersample = 2;
  /// Background colour (alpha is written as given).
  Rgba background = Rgba(0.93, 0.95, 0.97, 1.0);
  /// Whether to draw Scene::caption.
  bool draw_caption = true;
  /// Caption text size (em size in pixels, text.h) in [0, kMaxCaptionPx]; 0 picks
  /// CaptionSizePx(height), about height / 26 (18 px at 480). The caption is a block of
  /// DejaVu Sans lines, white over a translucent dark box, its top-left corner size / 3 pixels
  /// from the image's; lines wider than the image are wrapped (text.h, TextOverflow::kWrap).
  int caption_px = 0;
};

/// Largest RenderOptions::caption_px.
inline constexpr int kMaxCaptionPx = 256;

/// Largest accepted internal (supersampled) framebuffer width or height, in pixels.
inline constexpr int kMaxFramebufferSize = 8192;

/// Owns an OSMesa context (RGBA, 24-bit depth) and its framebuffer, and renders Scenes.
/// Not copyable; movable.
class Renderer {
 public:
  /// Creates the OSMesa context.
  /// @throws std::runtime_error if OSMesa cannot create a context.
  Renderer();
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders `scene` as seen by `camera` into a camera.width x camera.height RGBA8 image.
  /// @throws reflex::InputError for an invalid camera (ValidateCamera), a supersample factor
  /// outside [1, 4] or a framebuffer larger than kMaxFramebufferSize, or a scene item with a
  /// non-finite pose, point, size or colour, a negative size, a colour outside [0, 1] or a
  /// non-positive line width (the message names the item), a caption line that is not valid
  /// UTF-8, or caption_px outside [0, kMaxCaptionPx].
  /// @throws std::runtime_error if OSMesa cannot bind the framebuffer, or if the scene has a
  /// caption and the font DejaVu Sans cannot be found or loaded (install fonts-dejavu-core).
  Image Render(const Scene& scene, const Camera& camera, const RenderOptions& options = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: renders one frame with a temporary Renderer (creating a context costs a few
/// milliseconds; keep a Renderer to render many frames).
Image Render(const Scene& scene, const Camera& camera, const RenderOptions& options = {});

/// Checks every item of `scene` as Renderer::Render does.
/// @throws reflex::InputError naming the first bad item.
void ValidateScene(const Scene& scene);

}  // namespace reflex::render
