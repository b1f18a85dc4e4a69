// Headless offscreen rendering of a MuJoCo scene to RGB images, through EGL on Mesa's surfaceless
// platform (Debian: libegl-dev, libegl-mesa0, libgl1-mesa-dri; software rendering by llvmpipe on a
// machine without a GPU). One renderer owns one GL context and must stay on the thread that made
// it. The image size is the model's <visual><global offwidth offheight/>.
#pragma once

#include "png.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>

#include <codex/geometry/se3.hpp>

#include <string>
#include <vector>

namespace codex::mujoco {

// A free camera looking at `lookat` from `distance` metres, azimuth and elevation in degrees
// (MuJoCo's convention: elevation negative looks down).
struct CameraView {
  Vector3 lookat = Vector3(0, 0, 0.1);
  double distance = 0.8, azimuth_deg = 135, elevation_deg = -25;
};

class OffscreenRenderer {
 public:
  explicit OffscreenRenderer(const mjModel* model) : model_(model) {
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display)
      display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY) display_ = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (display_ == EGL_NO_DISPLAY) fail("no EGL display (is libegl-mesa0 installed?)");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display_, &major, &minor)) fail("eglInitialize failed");
    const EGLint attributes[] = {EGL_RED_SIZE,
                                 8,
                                 EGL_GREEN_SIZE,
                                 8,
                                 EGL_BLUE_SIZE,
                                 8,
                                 EGL_ALPHA_SIZE,
                                 8,
                                 EGL_DEPTH_SIZE,
                                 24,
                                 EGL_STENCIL_SIZE,
                                 8,
                                 EGL_SURFACE_TYPE,
                                 EGL_PBUFFER_BIT,
                                 EGL_RENDERABLE_TYPE,
                                 EGL_OPENGL_BIT,
                                 EGL_NONE};
    EGLConfig config;
    EGLint count = 0;
    if (!eglChooseConfig(display_, attributes, &config, 1, &count) || count < 1)
      fail("no EGL config with RGBA8, depth 24, stencil 8 for desktop OpenGL");
    if (!eglBindAPI(EGL_OPENGL_API)) fail("eglBindAPI(EGL_OPENGL_API) failed");
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
    if (context_ == EGL_NO_CONTEXT) fail("eglCreateContext failed");
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      fail("eglMakeCurrent (surfaceless) failed");
    mjv_defaultOption(&option_);
    mjv_defaultScene(&scene_);
    mjv_makeScene(model_, &scene_, 2000);
    mjr_defaultContext(&context_mj_);
    mjr_makeContext(model_, &context_mj_, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &context_mj_);
    if (context_mj_.currentBuffer != mjFB_OFFSCREEN)
      fail("MuJoCo could not use the offscreen buffer");
    width_ = context_mj_.offWidth;
    height_ = context_mj_.offHeight;
  }
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;
  ~OffscreenRenderer() {
    mjr_freeContext(&context_mj_);
    mjv_freeScene(&scene_);
    if (display_ != EGL_NO_DISPLAY) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
      eglTerminate(display_);
    }
  }

  int width() const { return width_; }
  int height() const { return height_; }

  // RGB pixels of the current state of `data`, top row first. `data` is only read (mjv_updateScene
  // takes a non-const pointer but does not change the simulation state). A non-empty `caption` is
  // drawn in the top-left corner with MuJoCo's own font (a video's stage label).
  std::vector<unsigned char> render(const mjData* data, const CameraView& view,
                                    const std::string& caption = "") {
    mjvCamera camera;
    mjv_defaultCamera(&camera);
    camera.type = mjCAMERA_FREE;
    for (int k = 0; k < 3; ++k) camera.lookat[k] = view.lookat(k);
    camera.distance = view.distance;
    camera.azimuth = view.azimuth_deg;
    camera.elevation = view.elevation_deg;
    mjv_updateScene(model_, const_cast<mjData*>(data), &option_, nullptr, &camera, mjCAT_ALL,
                    &scene_);
    const mjrRect viewport{0, 0, width_, height_};
    mjr_render(viewport, &scene_, &context_mj_);
    if (!caption.empty())
      mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, caption.c_str(), nullptr, &context_mj_);
    return read_pixels();
  }

  // 2-D plots drawn by MuJoCo's figure renderer (mjr_figure: axes, ticks, title, legend), laid out
  // row by row in a grid of `columns` over the whole image.
  std::vector<unsigned char> render_figures(const std::vector<mjvFigure*>& figures, int columns) {
    if (figures.empty() || columns < 1)
      throw Error("render_figures: needs at least one figure and one column");
    const int rows = (static_cast<int>(figures.size()) + columns - 1) / columns;
    const int w = width_ / columns, h = height_ / rows;
    mjr_rectangle(mjrRect{0, 0, width_, height_}, 1, 1, 1, 1);
    for (std::size_t k = 0; k < figures.size(); ++k) {
      const int col = static_cast<int>(k) % columns, row = static_cast<int>(k) / columns;
      // OpenGL's origin is the bottom-left corner: the first row is the top one.
      mjr_figure(mjrRect{col * w, height_ - (row + 1) * h, w, h}, figures[k], &context_mj_);
    }
    return read_pixels();
  }

  std::string render_png(const mjData* data, const CameraView& view) {
    return encode_png(render(data, view), width_, height_);
  }

 private:
  std::vector<unsigned char> read_pixels() {
    const mjrRect viewport{0, 0, width_, height_};
    std::vector<unsigned char> bottom_first(static_cast<std::size_t>(width_) * height_ * 3);
    mjr_readPixels(bottom_first.data(), nullptr, viewport, &context_mj_);
    std::vector<unsigned char> top_first(bottom_first.size());
    const std::size_t row = static_cast<std::size_t>(width_) * 3;
    for (int y = 0; y < height_; ++y)
      std::copy_n(bottom_first.data() + static_cast<std::size_t>(height_ - 1 - y) * row, row,
                  top_first.data() + static_cast<std::size_t>(y) * row);
    return top_first;
  }

  [[noreturn]] static void fail(const std::string& what) {
    throw Error("offscreen rendering: " + what + " (EGL error 0x" + hex(eglGetError()) + ")");
  }
  static std::string hex(EGLint v) {
    char buffer[16];
    std::snprintf(buffer, sizeof(buffer), "%04x", static_cast<unsigned>(v));
    return buffer;
  }

  const mjModel* model_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  mjvOption option_;
  mjvScene scene_;
  mjrContext context_mj_;
  int width_ = 0, height_ = 0;
};

}  // namespace codex::mujoco
