#pragma once
// Headless rendering of a MuJoCo model's camera through EGL (no display, no GPU: Mesa's
// llvmpipe), as ../../shared notes measured: a surfaceless EGL display, an OpenGL compatibility
// context made current with no surface, MuJoCo's offscreen framebuffer.
//
// One Renderer per process and thread (the EGL context is made current on the constructing
// thread). render() returns the camera's colour and its depth turned into heights above the
// table (metres), both with rows top to bottom (mjr_readPixels' rows are bottom-up).

#include <cstdint>
#include <vector>

#include <mujoco/mujoco.h>

namespace sim {

struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // height x width x 3, rows top to bottom
  std::vector<float> height_m;    // height x width, metres above z = 0 (the table top)
};

class Renderer {
 public:
  // Throws std::runtime_error when EGL or the GL context cannot be set up (the message says
  // which call failed).
  Renderer(const mjModel* model, int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The view of camera `camera_id`, which must look straight down from camera_z.
  Frame render(mjData* data, int camera_id, double camera_z);

 private:
  const mjModel* m_model;
  int m_width, m_height;
  void* m_display = nullptr;  // EGLDisplay
  void* m_context = nullptr;  // EGLContext
  mjvScene m_scene;
  mjrContext m_gl;
  mjvOption m_option;
  std::vector<std::uint8_t> m_rgb;
  std::vector<float> m_depth;
};

}  // namespace sim
