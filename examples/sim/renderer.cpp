#include "renderer.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace sim {

namespace {

[[noreturn]] void egl_fail(const char* call) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", static_cast<unsigned>(eglGetError()));
  throw std::runtime_error(std::string("cannot set up headless OpenGL: ") + call +
                           " failed (EGL error " + code +
                           "; Mesa's EGL and llvmpipe are in libegl-mesa0 and libgl1-mesa-dri)");
}

EGLDisplay surfaceless_display() {
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  EGLDisplay display = EGL_NO_DISPLAY;
  if (get_platform_display)
    display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY)
    display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (display == EGL_NO_DISPLAY)
    egl_fail("eglGetPlatformDisplayEXT(SURFACELESS_MESA)");
  return display;
}

}  // namespace

Renderer::Renderer(const mjModel* model, int width, int height)
    : m_model(model), m_width(width), m_height(height) {
  // llvmpipe renders a 96 x 96 frame fastest on one thread (its default is one per core, which
  // only adds hand-offs at this size and competes with the physics and the policy).
  setenv("LP_NUM_THREADS", "1", 0);
  EGLDisplay display = surfaceless_display();
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor))
    egl_fail("eglInitialize");
  m_display = display;
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE,
                                      EGL_PBUFFER_BIT,
                                      EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT,
                                      EGL_RED_SIZE,
                                      8,
                                      EGL_GREEN_SIZE,
                                      8,
                                      EGL_BLUE_SIZE,
                                      8,
                                      EGL_DEPTH_SIZE,
                                      24,
                                      EGL_NONE};
  EGLConfig config;
  EGLint configs = 0;
  if (!eglChooseConfig(display, config_attributes, &config, 1, &configs) || configs < 1)
    egl_fail("eglChooseConfig");
  if (!eglBindAPI(EGL_OPENGL_API))
    egl_fail("eglBindAPI(EGL_OPENGL_API)");
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  if (context == EGL_NO_CONTEXT)
    egl_fail("eglCreateContext");
  m_context = context;
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
    egl_fail("eglMakeCurrent");

  mjv_defaultScene(&m_scene);
  mjv_makeScene(m_model, &m_scene, 200);
  mjr_defaultContext(&m_gl);
  mjr_makeContext(m_model, &m_gl, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &m_gl);
  if (m_gl.currentBuffer != mjFB_OFFSCREEN || m_gl.offWidth < width || m_gl.offHeight < height)
    throw std::runtime_error("MuJoCo's offscreen framebuffer is not " + std::to_string(width) +
                             "x" + std::to_string(height) + " (the model's offwidth/offheight)");
  mjv_defaultOption(&m_option);
  // Group 3 holds what the camera must not see (the gripper).
  m_option.geomgroup[3] = 0;
  m_rgb.resize(static_cast<std::size_t>(width * height * 3));
  m_depth.resize(static_cast<std::size_t>(width * height));
}

Renderer::~Renderer() {
  mjr_freeContext(&m_gl);
  mjv_freeScene(&m_scene);
  if (m_display) {
    eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (m_context)
      eglDestroyContext(m_display, m_context);
    eglTerminate(m_display);
  }
}

Frame Renderer::render(mjData* data, int camera_id, double camera_z) {
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FIXED;
  camera.fixedcamid = camera_id;
  mjv_updateScene(m_model, data, &m_option, nullptr, &camera, mjCAT_ALL, &m_scene);
  const mjrRect viewport{0, 0, m_width, m_height};
  mjr_render(viewport, &m_scene, &m_gl);
  mjr_readPixels(m_rgb.data(), m_depth.data(), viewport, &m_gl);

  // The depth buffer holds OpenGL's window depth in [0, 1] between the near and far planes;
  // the eye-space distance along the optical axis is near far / (far - d (far - near)), and
  // the camera looks straight down, so height = camera_z - distance.
  const double extent = m_model->stat.extent;
  const double znear = m_model->vis.map.znear * extent, zfar = m_model->vis.map.zfar * extent;
  Frame frame;
  frame.width = m_width;
  frame.height = m_height;
  frame.rgb.resize(m_rgb.size());
  frame.height_m.resize(m_depth.size());
  const auto w = static_cast<std::size_t>(m_width);
  for (std::size_t row = 0; row < static_cast<std::size_t>(m_height); ++row) {
    const std::size_t src = static_cast<std::size_t>(m_height) - 1 - row;
    for (std::size_t col = 0; col < w; ++col) {
      for (std::size_t c = 0; c < 3; ++c)
        frame.rgb[(row * w + col) * 3 + c] = m_rgb[(src * w + col) * 3 + c];
      const double d = m_depth[src * w + col];
      const double distance = znear * zfar / (zfar - d * (zfar - znear));
      frame.height_m[row * w + col] = static_cast<float>(camera_z - distance);
    }
  }
  return frame;
}

}  // namespace sim
