// The one OpenGL 3.3 core renderer (headless frames, figures and the GUI share it). It draws a
// RenderScene into whatever framebuffer is bound in the current context; it never creates a
// context or a window. gl* symbols stay unresolved in arvo_render: the executable links the GL
// library that matches its context (libOSMesa headless, libOpenGL for GLFW windows).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/render/render_scene.hpp"

namespace arvo::render {

/// What to draw besides the agents. Sizes in pixels.
struct RenderStyle {
  bool clear = true;             ///< clear the framebuffer to the background first
  bool headings = true;          ///< heading marks
  bool goals = true;             ///< red goal arrows
  bool legend = true;
  bool clock = true;
  bool scale_bar = true;
  float outline_px = 1.5f;       ///< agent outline width
  float text_scale = 0.f;        ///< stb_easy_font scale; 0 = from the image height
  Rgba background{0.90f, 0.90f, 0.90f, 1.f};  ///< outside the scene rectangle (if any)
  Rgba ground{1.f, 1.f, 1.f, 1.f};           ///< inside it, and everywhere without one
};

class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Compiles the shaders and creates buffers. Needs a current GL 3.3 core context. Returns
  /// false and sets *error (shader log, missing GL) on failure.
  bool init(std::string* error);
  /// Frees GL objects (the context must still be current). Called by the destructor otherwise
  /// only if init() succeeded and shutdown() was not called; then the context must be current.
  void shutdown();
  bool initialised() const;

  /// Draws the scene over the viewport (0, 0, camera.width, camera.height) of the bound
  /// framebuffer. Leaves blending enabled and the renderer's program bound.
  void draw(const RenderScene& scene, const Camera& camera, const RenderStyle& style = {});

  /// Reads the bound framebuffer as RGBA8, bottom row first (GL order). RGBA, not RGB: llvmpipe
  /// reads RGBA with a plain copy, about 5x faster than RGB.
  static void readPixelsRgba(int width, int height, std::uint8_t* out);
  /// glGetString(GL_VERSION) and GL_RENDERER of the current context ("" if none).
  static std::string glVersion();
  static std::string glRenderer();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arvo::render
