# reflex::render: headless rendering of a world state (render/scene.h) through OSMesa with the
# legacy fixed-function OpenGL pipeline, PNG files through libpng, tolerant image comparison,
# and the reflex_render CLI. It depends on world/robot_model.h (the RobotModel types; the CLI also
# on world/urdf_loader.h and world/named_poses.h), Eigen and
# reflex::errors (ik/errors.h) only, never on the rest of ik/ nor on engine/
# (tests/setup/layering_check.cmake checks the includes).
#
# Debian packages: libosmesa6-dev (OSMesa and its GL headers, GL/gl.h through mesa-common-dev)
# and libpng-dev. libOSMesa exports the whole GL API itself, so libGL is NOT linked (linking
# glvnd's libGL would route gl* calls away from the OSMesa context). Captions (text.h): FreeType
# (libfreetype-dev) draws the glyphs, fontconfig (libfontconfig-dev) finds the font file by family
# name, DejaVu Sans (fonts-dejavu-core).
reflex_find_pkg_config(OSMESA osmesa libosmesa6-dev)
reflex_find_package(PNG libpng-dev)
reflex_find_package(Freetype libfreetype-dev)
reflex_find_package(Fontconfig libfontconfig-dev)

reflex_add_library(render
  SOURCES
    camera.cc
    image_diff.cc
    png_writer.cc
    renderer.cc
    scene.cc
    text.cc
  PUBLIC_DEPS
    Eigen3::Eigen
    reflex::world
    reflex::errors
  PRIVATE_DEPS
    PkgConfig::OSMESA
    PNG::PNG
    Freetype::Freetype
    Fontconfig::Fontconfig
  INSTALL render
)

# The CLI: renders a URDF (--urdf) at given joint angles or a named pose to a PNG. The target is
# reflex_render_cli (reflex_render is the library); the program is called reflex_render. Its
# command line is the library reflex::render_command, which the fuzz target render_cli calls.
reflex_add_library(render_command SOURCES render_command.cc PUBLIC_DEPS reflex::render
  PRIVATE_DEPS reflex::world)
reflex_add_executable(reflex_render_cli SOURCES reflex_render_main.cc DEPS reflex::render_command)
set_target_properties(reflex_render_cli PROPERTIES OUTPUT_NAME reflex_render)

# reflex::plot: line plots of number series (render/plot.h) as PNG and SVG through PLplot's cairo
# drivers. A target of its own, so that plotting needs neither OSMesa nor the world library: it
# depends on Eigen and reflex::errors only. PLplot is linked PRIVATE (its C header defines
# lower-case macros such as plline and must not leak). Only the scenario suite uses it: it is
# built with the scenarios (REFLEX_BUILD_SCENARIOS) and is not part of the package.
#
# Debian packages: libplplot-dev (plplot.pc) and plplot-driver-cairo (pngcairo, svgcairo); the
# text is drawn with fontconfig's "sans", DejaVu Sans from fonts-dejavu-core.
if(REFLEX_BUILD_SCENARIOS)
  reflex_find_pkg_config(PLPLOT plplot libplplot-dev)
  reflex_add_library(plot
    SOURCES
      plot.cc
    PUBLIC_DEPS
      Eigen3::Eigen
      reflex::errors
    PRIVATE_DEPS
      PkgConfig::PLPLOT
  )
endif()
