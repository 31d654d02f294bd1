#include "src/viewer/window.hpp"

#include "engine/io/image.hpp"
#include "engine/render/measure.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/render/tonemap.hpp"
#include "engine/tour/node_cache.hpp"
#include "src/viewer/input.hpp"
#include "src/viewer/minimap.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <future>
#include <iostream>
#include <numeric>
#include <thread>
#include <vector>

namespace occ::viewer {

namespace {

std::string g_glfwError;  // the last GLFW error, for the one-line "no display" message

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string qualityName(const RenderOptions& o) {
  std::string s(samplingName(o.sampling));
  if (o.pixelDuplication) s += " + dup";
  if (o.supersamples > 1) s += " + ss" + std::to_string(o.supersamples);
  if (o.fastMath) s += " + fast math";
  return s;
}

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("occ view: shader does not compile: ") + log);
  }
  return s;
}

// One full-screen triangle sampling the frame texture texel for texel (GL_NEAREST, and the
// frame is exactly the framebuffer's size): what is on screen is the tone-mapped frame itself.
const char* kVertex = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);  // (0,0) (2,0) (0,2)
  // The frame's first row is the top of the picture and the texture's first row is t = 0.
  uv = vec2(p.x, 1.0 - p.y);
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";
const char* kFragment = R"(#version 330 core
in vec2 uv;
out vec4 color;
uniform sampler2D frame;
void main() { color = vec4(texture(frame, uv).rgb, 1.0); }
)";

Key mapKey(int key, int mods) {
  (void)mods;
  switch (key) {
    case GLFW_KEY_LEFT: return Key::Left;
    case GLFW_KEY_RIGHT: return Key::Right;
    case GLFW_KEY_UP: return Key::Up;
    case GLFW_KEY_DOWN: return Key::Down;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: return Key::ZoomIn;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: return Key::ZoomOut;
    case GLFW_KEY_F: return Key::Fullscreen;
    case GLFW_KEY_S: return Key::Screenshot;
    case GLFW_KEY_ESCAPE: return Key::Quit;
    case GLFW_KEY_1: return Key::SamplingPoint;
    case GLFW_KEY_2: return Key::SamplingU;
    case GLFW_KEY_3: return Key::SamplingV;
    case GLFW_KEY_4: return Key::SamplingBilinear;
    case GLFW_KEY_5: return Key::SamplingBicubic;
    case GLFW_KEY_D: return Key::ToggleDuplication;
    case GLFW_KEY_G: return Key::CycleSupersamples;
    case GLFW_KEY_Q: return Key::ToggleLiveQuality;
    case GLFW_KEY_RIGHT_BRACKET: return Key::ExposureUp;
    case GLFW_KEY_LEFT_BRACKET: return Key::ExposureDown;
    case GLFW_KEY_0: return Key::ExposureReset;
    case GLFW_KEY_H: return Key::ToggleHud;
    default: return Key(-1);
  }
}

struct Measure {  // --bench
  std::vector<double> movingFrameMs, movingLatencyMs, restLatencyMs, restRenderMs;
};

using occ::median;

class Viewer {
 public:
  Viewer(std::shared_ptr<const Tour> tour, const ViewerOptions& o)
      : tour_(std::move(tour)),
        opt_(o),
        cache_(*tour_),
        session_(tour_, cache_, SessionOptions{o.width, o.height}),
        input_(session_, InputConfig{}, makeQuality(o)),
        miniMap_(layoutMiniMap(*tour_)) {
    input_.setHudVisible(o.hud);
    if (o.script) player_ = std::make_unique<Player>(*o.script, session_, cache_, o.play);
  }
  ~Viewer() { shutdown(); }

  int run();

 private:
  static Quality makeQuality(const ViewerOptions& o) {
    Quality q;
    q.rest = qualityPreset(o.restQuality);
    q.moving = qualityPreset(o.movingQuality);
    q.live = o.live;
    q.exposureEv = o.exposureEv;
    return q;
  }
  void open();
  void shutdown();
  void installCallbacks();
  void frame(double dt);
  void draw();
  void drawHud();
  void drawHotspots();
  void drawMiniMap();
  void readBack(std::vector<std::uint8_t>& rgb, int& w, int& h);
  void screenshot(const std::string& path);
  void toggleFullscreen();
  void act(WindowAction a);
  double scale() const;  // framebuffer pixels per screen coordinate
  void bench();
  void idle();
  void toneMapBands(const Frame& f, double ev, ToneMap tm, std::vector<std::uint8_t>& out);
  std::vector<Frame> bandFrames_;
  std::vector<std::vector<std::uint8_t>> bandRgb8_;

  std::shared_ptr<const Tour> tour_;
  ViewerOptions opt_;
  NodeCache cache_;
  Session session_;
  ViewerInput input_;
  MiniMap miniMap_;
  std::unique_ptr<Player> player_;
  int failedSteps_ = 0;

  // The full-quality frame of a view at rest, cast on a background thread so that input arriving
  // meanwhile is answered by the next fast frame instead of waiting for it (interactive runs only;
  // --frames casts it in line, so a run is reproducible).
  struct RestJob {
    bool active = false;
    std::future<void> done;
    Frame frame;
    ViewerInput::ViewKey key;
    FramePlan plan;
    double started = 0.0;
  };
  RestJob rest_;
  bool startRestJob(const FramePlan& plan);
  void collectRestJob();
  bool stoppedReported_ = false;

  GLFWwindow* window_ = nullptr;
  bool imgui_ = false;
  GLuint program_ = 0, vao_ = 0, texture_ = 0;
  int texW_ = 0, texH_ = 0;
  Frame frame_;
  std::vector<std::uint8_t> rgb8_;
  double shownExposure_ = std::nan("");
  bool frameDirty_ = false;

  // Window state for leaving fullscreen.
  int savedX_ = 0, savedY_ = 0, savedW_ = 0, savedH_ = 0;
  bool quit_ = false, shotWanted_ = false;
  std::string message_;  // bottom line of the HUD ("saved occ-view-....png")
  double messageUntil_ = 0.0;

  // HUD numbers.
  double fps_ = 0.0, lastRenderMs_ = 0.0, lastToneMs_ = 0.0, lastToneOnlyMs_ = 0.0;  // cast; tone map + upload
  bool lastAtRest_ = true;
  long framesShown_ = 0;
  long casts_ = 0;  // frames with new content (the HUD's fps counts these, not redraws)
};

double Viewer::scale() const {
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  return ww > 0 ? double(fw) / ww : 1.0;
}

void Viewer::open() {
  glfwSetErrorCallback([](int, const char* d) { g_glfwError = d ? d : ""; });
  if (!glfwInit())
    throw NoDisplay("cannot open a window (" + g_glfwError +
                    "); `occ play` renders tours without a display");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  const std::string title = "occ view - " + tour_->title;
  window_ = glfwCreateWindow(opt_.width, opt_.height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw NoDisplay("cannot open an OpenGL 3.3 window (" + g_glfwError +
                    "); `occ play` renders tours without a display");
  }
  glfwMakeContextCurrent(window_);
  // Frames are paced by the ray caster; waiting for vertical sync would only add latency.
  glfwSwapInterval(0);

  program_ = glCreateProgram();
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  glGenVertexArrays(1, &vao_);
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);

  int fw = 0, fh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  input_.resize(fw, fh);

  installCallbacks();
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini littering the working directory
  ImGui::StyleColorsDark();
  // install_callbacks: ImGui chains to the viewer's callbacks installed just before.
  ImGui_ImplGlfw_InitForOpenGL(window_, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  imgui_ = true;
}

void Viewer::shutdown() {
  if (imgui_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    imgui_ = false;
  }
  if (window_) {
    glDeleteTextures(1, &texture_);
    glDeleteVertexArrays(1, &vao_);
    glDeleteProgram(program_);
    glfwDestroyWindow(window_);
    glfwTerminate();
    window_ = nullptr;
  }
}

void Viewer::installCallbacks() {
  glfwSetWindowUserPointer(window_, this);
  glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int) {
    Viewer* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (button != GLFW_MOUSE_BUTTON_LEFT) return;
    // A press on the HUD (the mini map, a text window) belongs to the HUD.
    if (action == GLFW_PRESS && v->imgui_ && v->input_.hudVisible() &&
        ImGui::GetIO().WantCaptureMouse)
      return;
    double x = 0, y = 0;
    glfwGetCursorPos(w, &x, &y);
    const double s = v->scale();
    v->input_.mouseButton(action == GLFW_PRESS, x * s, y * s, glfwGetTime());
  });
  glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
    Viewer* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    const double s = v->scale();
    v->input_.mouseMove(x * s, y * s, glfwGetTime());
  });
  glfwSetCursorEnterCallback(window_, [](GLFWwindow* w, int entered) {
    if (!entered) static_cast<Viewer*>(glfwGetWindowUserPointer(w))->input_.mouseLeave();
  });
  glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) {
    Viewer* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (v->imgui_ && v->input_.hudVisible() && ImGui::GetIO().WantCaptureMouse) return;
    v->input_.scroll(dy);
  });
  glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
    Viewer* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (action == GLFW_REPEAT) return;  // held keys are tracked by press and release
    const Key k = mapKey(key, mods);
    if (int(k) < 0) return;
    v->act(v->input_.key(k, action == GLFW_PRESS));
  });
  glfwSetFramebufferSizeCallback(window_, [](GLFWwindow* w, int fw, int fh) {
    if (fw > 0 && fh > 0) static_cast<Viewer*>(glfwGetWindowUserPointer(w))->input_.resize(fw, fh);
  });
}

void Viewer::act(WindowAction a) {
  switch (a) {
    case WindowAction::Quit: quit_ = true; break;
    case WindowAction::Fullscreen: toggleFullscreen(); break;
    case WindowAction::Screenshot: shotWanted_ = true; break;
    case WindowAction::None: break;
  }
}

void Viewer::toggleFullscreen() {
  if (glfwGetWindowMonitor(window_)) {
    glfwSetWindowMonitor(window_, nullptr, savedX_, savedY_, savedW_, savedH_, 0);
    return;
  }
  GLFWmonitor* m = glfwGetPrimaryMonitor();
  const GLFWvidmode* mode = m ? glfwGetVideoMode(m) : nullptr;
  if (!mode) return;
  glfwGetWindowPos(window_, &savedX_, &savedY_);
  glfwGetWindowSize(window_, &savedW_, &savedH_);
  glfwSetWindowMonitor(window_, m, 0, 0, mode->width, mode->height, mode->refreshRate);
}

void Viewer::readBack(std::vector<std::uint8_t>& rgb, int& fw, int& fh) {
  glfwGetFramebufferSize(window_, &fw, &fh);
  std::vector<std::uint8_t> rows(std::size_t(fw) * fh * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, fw, fh, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  // OpenGL's rows are bottom up, PNG's top down.
  rgb.resize(rows.size());
  const std::size_t stride = std::size_t(fw) * 3;
  for (int y = 0; y < fh; ++y)
    std::copy_n(rows.data() + std::size_t(fh - 1 - y) * stride, stride, rgb.data() + y * stride);
}

void Viewer::screenshot(const std::string& path) {
  std::vector<std::uint8_t> rgb;
  int w = 0, h = 0;
  readBack(rgb, w, h);
  writeImage(path, w, h, 3, rgb.data(), "png");
}

// occ::toneMapToSrgb8 (the shared tone map, unchanged) over horizontal bands in parallel: at
// 1280x800 on one core it costs several times the fast cast (measured: docs/viewer.md). The band
// buffers are kept, so a stable size allocates nothing.
void Viewer::toneMapBands(const Frame& f, double ev, ToneMap tm, std::vector<std::uint8_t>& out) {
  const int w = f.width, h = f.height;
  const std::size_t n = std::size_t(w) * h * 3;
  out.resize(n);
  const int bands = std::clamp(int(std::thread::hardware_concurrency()) * 2, 1, std::max(h, 1));
  bandFrames_.resize(std::size_t(bands));
  bandRgb8_.resize(std::size_t(bands));
  tbb::parallel_for(0, bands, [&](int b) {
    const int y0 = h * b / bands, y1 = h * (b + 1) / bands;
    const std::size_t from = std::size_t(y0) * w * 3, to = std::size_t(y1) * w * 3;
    Frame& bf = bandFrames_[std::size_t(b)];
    bf.width = w, bf.height = y1 - y0;
    bf.rgb.assign(f.rgb.begin() + std::ptrdiff_t(from), f.rgb.begin() + std::ptrdiff_t(to));
    toneMapToSrgb8(bf, ev, tm, bandRgb8_[std::size_t(b)]);
    std::copy(bandRgb8_[std::size_t(b)].begin(), bandRgb8_[std::size_t(b)].end(),
              out.begin() + std::ptrdiff_t(from));
  });
}

// Between frames: poll while anything moves or plays; otherwise sleep until an event (or the
// rest job's wake-up, or 0.1 s for the HUD and background loads) instead of spinning, which would
// also take the cores from the rest job.
void Viewer::idle() {
  const FramePlan next = input_.plan();
  const bool scripted = player_ && !player_->done();
  if (opt_.frames == 0 && !scripted && !input_.moving() && (!next.render || rest_.active))
    glfwWaitEventsTimeout(0.1);
  else
    glfwPollEvents();
}

bool Viewer::startRestJob(const FramePlan& plan) {
  // Only a single node on screen (a transition is never at rest) whose map is in memory.
  const auto layers = session_.layers();
  if (layers.size() != 1 || session_.inTransition()) return false;
  std::shared_ptr<const RenderMap> map = cache_.get(layers[0].node);
  if (!map) return false;
  rest_.active = true;
  rest_.key = input_.viewKey();
  rest_.plan = plan;
  rest_.started = now();
  const Camera cam = layers[0].camera;
  const int w = session_.options().width, h = session_.options().height;
  // The node's exposure scales the linear frame as Session::render does for one layer.
  const float scale = float(std::exp2(session_.node().exposure));
  const RenderOptions ro = plan.options;
  Frame* out = &rest_.frame;
  rest_.done = std::async(std::launch::async, [map, cam, ro, w, h, scale, out] {
    renderFrame(*map, cam, ro, w, h, *out);
    if (scale != 1.0f)
      for (float& v : out->rgb) v *= scale;
    glfwPostEmptyEvent();  // wakes the event wait of idle() (thread-safe in GLFW)
  });
  return true;
}

void Viewer::collectRestJob() {
  if (!rest_.active ||
      rest_.done.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  rest_.done.get();
  rest_.active = false;
  // Shown only if the view is still the one it was cast for (else the next rest casts anew).
  const FramePlan now_ = input_.plan();
  if (rest_.key == input_.viewKey() && now_.atRest) {
    std::swap(frame_, rest_.frame);
    lastRenderMs_ = (now() - rest_.started) * 1e3;
    lastAtRest_ = true;
    ++casts_;
    input_.rendered(rest_.plan);
    frameDirty_ = true;
  }
}

// One frame: time, input, ray cast if planned, tone map, draw.
void Viewer::frame(double dt) {
  if (player_ && !player_->done()) {
    // The script's clock is its own (1 / fps a frame); input still turns the view meanwhile.
    for (const StepResult& r : player_->advanceFrame()) {
      if (r.ok) continue;
      ++failedSteps_;
      const Step& step = opt_.script->steps[std::size_t(r.index)];
      std::cerr << stepPlace(*opt_.script, step) << ": error: " << step.name << ": "
                << r.message << "\n";
    }
    input_.update(dt, false);
  } else {
    input_.update(dt);
  }
  collectRestJob();
  const FramePlan plan = input_.plan();
  const bool inBackground = plan.render && plan.atRest && opt_.frames == 0 &&
                            (rest_.active || startRestJob(plan));
  if (plan.render && !inBackground) {
    const double t0 = now();
    const SessionRenderInfo info = session_.render(plan.options, frame_);
    lastRenderMs_ = (now() - t0) * 1e3;
    lastAtRest_ = plan.atRest;
    ++casts_;
    input_.rendered(plan, !info.mapMissing);
    frameDirty_ = true;
  }
  // Exposure is the last step: a new exposure re-tone-maps the frame, it does not re-cast it.
  if (frameDirty_ || shownExposure_ != input_.quality().exposureEv) {
    const double t0 = now();
    toneMapBands(frame_, input_.quality().exposureEv, input_.quality().toneMap, rgb8_);
    shownExposure_ = input_.quality().exposureEv;
    lastToneOnlyMs_ = (now() - t0) * 1e3;
    glBindTexture(GL_TEXTURE_2D, texture_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (frame_.width != texW_ || frame_.height != texH_) {
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, frame_.width, frame_.height, 0, GL_RGB,
                   GL_UNSIGNED_BYTE, rgb8_.data());
      texW_ = frame_.width, texH_ = frame_.height;
    } else {
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, texW_, texH_, GL_RGB, GL_UNSIGNED_BYTE,
                      rgb8_.data());
    }
    frameDirty_ = false;
    lastToneMs_ = (now() - t0) * 1e3;
  }
  draw();
}

void Viewer::draw() {
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glViewport(0, 0, fw, fh);
  glClearColor(0.f, 0.f, 0.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT);
  if (texW_ > 0) {
    glUseProgram(program_);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glUniform1i(glGetUniformLocation(program_, "frame"), 0);
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  if (input_.hudVisible()) {
    drawHotspots();
    drawHud();
    drawMiniMap();
  }
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

// Markers where the hotspots are in the panorama: a link is a ring with an arrow, an info
// hotspot a filled square with an "i"; the hovered one grows and shows its title or text.
void Viewer::drawHotspots() {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const double s = scale();
  const TourNode& node = session_.node();
  const int hovered = input_.hovered(), shown = input_.infoShown();
  for (const HotspotOnScreen& h : session_.hotspotsOnScreen()) {
    const ImVec2 c(float(h.x / s), float(h.y / s));
    const bool hot = h.index == hovered;
    const float r = hot ? 16.f : 11.f;
    if (h.link) {
      const ImU32 fill = hot ? IM_COL32(40, 170, 255, 230) : IM_COL32(20, 110, 200, 170);
      dl->AddCircleFilled(c, r, fill, 24);
      dl->AddCircle(c, r, IM_COL32(255, 255, 255, 255), 24, hot ? 3.f : 2.f);
      // An arrow pointing ahead: "go there".
      dl->AddTriangleFilled(ImVec2(c.x, c.y - r * 0.6f), ImVec2(c.x - r * 0.5f, c.y + r * 0.4f),
                            ImVec2(c.x + r * 0.5f, c.y + r * 0.4f), IM_COL32(255, 255, 255, 255));
    } else {
      const ImU32 fill = hot || h.index == shown ? IM_COL32(255, 200, 40, 240)
                                                 : IM_COL32(220, 150, 20, 180);
      dl->AddRectFilled(ImVec2(c.x - r, c.y - r), ImVec2(c.x + r, c.y + r), fill, 3.f);
      dl->AddRect(ImVec2(c.x - r, c.y - r), ImVec2(c.x + r, c.y + r), IM_COL32(255, 255, 255, 255),
                  3.f, 0, hot ? 3.f : 2.f);
      const ImVec2 ts = ImGui::CalcTextSize("i");
      dl->AddText(ImVec2(c.x - ts.x / 2, c.y - ts.y / 2), IM_COL32(40, 20, 0, 255), "i");
    }
    if (hot) {
      const Hotspot& hs = node.hotspots[std::size_t(h.index)];
      std::string label = hs.title;
      if (hs.isLink()) {
        const TourNode& to = session_.tour().nodes[std::size_t(hs.targetIndex)];
        if (label.empty()) label = to.title.empty() ? to.id : to.title;
        label = "-> " + label;
      } else if (label.empty()) {
        label = hs.text.empty() ? hs.id : hs.text;
      }
      ImGui::SetNextWindowPos(ImVec2(c.x + r + 6.f, c.y - r), ImGuiCond_Always);
      ImGui::SetNextWindowBgAlpha(0.85f);
      ImGui::Begin("##hover", nullptr,
                   ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                       ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoFocusOnAppearing |
                       ImGuiWindowFlags_NoNav);
      ImGui::TextUnformatted(label.c_str());
      if (!hs.isLink() && !hs.title.empty() && !hs.text.empty()) {
        ImGui::PushTextWrapPos(ImGui::GetFontSize() * 24.f);
        ImGui::TextUnformatted(hs.text.c_str());
        ImGui::PopTextWrapPos();
      }
      ImGui::End();
    }
  }
  // A clicked info hotspot keeps its text on screen until the next click elsewhere.
  if (shown >= 0 && shown != hovered && shown < int(node.hotspots.size())) {
    const Hotspot& hs = node.hotspots[std::size_t(shown)];
    const ImVec2 d = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(d.x * 0.5f, d.y * 0.92f), ImGuiCond_Always, ImVec2(0.5f, 1.f));
    ImGui::SetNextWindowBgAlpha(0.9f);
    ImGui::Begin("##info", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                     ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
    if (!hs.title.empty()) ImGui::TextColored(ImVec4(1.f, 0.8f, 0.2f, 1.f), "%s", hs.title.c_str());
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30.f);
    ImGui::TextUnformatted(hs.text.empty() ? hs.id.c_str() : hs.text.c_str());
    ImGui::PopTextWrapPos();
    ImGui::End();
  }
}

void Viewer::drawHud() {
  ImGui::SetNextWindowPos(ImVec2(8.f, 8.f), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("##hud", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav |
                   ImGuiWindowFlags_NoInputs);
  const TourNode& n = session_.node();
  ImGui::Text("%s", n.title.empty() ? n.id.c_str() : n.title.c_str());
  // Frames cast per second: at rest the window only redraws (on events), so it shows no rate.
  if (input_.moving() || fps_ > 0.0)
    ImGui::Text("%.1f fps   last cast %.1f ms", fps_, lastRenderMs_);
  else
    ImGui::Text("still   last cast %.1f ms", lastRenderMs_);
  const Quality& q = input_.quality();
  if (q.live)
    ImGui::Text("%s: %s", lastAtRest_ ? "at rest" : "moving",
                qualityName(lastAtRest_ ? q.rest : q.moving).c_str());
  else
    ImGui::Text("fixed: %s", qualityName(q.rest).c_str());
  ImGui::Text("exposure %+.1f EV (node %+.1f)", q.exposureEv, n.exposure);
  const std::string status = session_.status();
  if (!status.empty()) ImGui::TextColored(ImVec4(1.f, 0.6f, 0.3f, 1.f), "%s", status.c_str());
  if (!message_.empty() && glfwGetTime() < messageUntil_) ImGui::Text("%s", message_.c_str());
  ImGui::TextDisabled("drag/arrows look  wheel/+- zoom  1-5 sampling  D dup  G ss  Q live");
  ImGui::TextDisabled("[ ] exposure  F fullscreen  S screenshot  H hud  Esc quit");
  ImGui::End();
}

// The tour graph, the current node highlighted; a click on a node goes there.
void Viewer::drawMiniMap() {
  if (tour_->nodes.size() < 2) return;
  const float side = 150.f, pad = 12.f;
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x - 8.f, 8.f), ImGuiCond_Always, ImVec2(1.f, 0.f));
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("##minimap", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
  const ImVec2 o = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("##plan", ImVec2(side + 2 * pad, side + 2 * pad));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  auto at = [&](int i) {
    const auto& p = miniMap_.nodes[std::size_t(i)];
    return ImVec2(o.x + pad + float(p.x) * side, o.y + pad + float(p.y) * side);
  };
  for (const auto& [a, b] : miniMap_.edges)
    dl->AddLine(at(a), at(b), IM_COL32(200, 200, 200, 160), 2.f);
  const int current = session_.currentNode();
  int hoveredNode = -1;
  if (ImGui::IsItemHovered()) {
    const ImVec2 m = ImGui::GetIO().MousePos;
    hoveredNode = miniMapNodeAt(miniMap_, (m.x - o.x - pad) / side, (m.y - o.y - pad) / side,
                                10.0 / side);
  }
  for (int i = 0; i < int(miniMap_.nodes.size()); ++i) {
    const bool cur = i == current;
    dl->AddCircleFilled(at(i), cur ? 7.f : 5.f,
                        cur ? IM_COL32(255, 80, 60, 255)
                            : i == hoveredNode ? IM_COL32(255, 255, 255, 255)
                                               : IM_COL32(150, 190, 255, 255));
  }
  if (hoveredNode >= 0) {
    const TourNode& t = tour_->nodes[std::size_t(hoveredNode)];
    ImGui::SetTooltip("%s", t.title.empty() ? t.id.c_str() : t.title.c_str());
    if (ImGui::IsItemClicked() && hoveredNode != current) session_.goTo(t.id);
  }
  ImGui::End();
}

// --bench: synthetic drags through ViewerInput, the path the mouse callbacks take. Latency runs
// from handing the event to ViewerInput to glFinish after the swap of the frame that shows it
// (a real event also waits in the window system's queue for the next poll: up to one frame).
void Viewer::bench() {
  const double t00 = now();
  Measure m;
  std::vector<double> contendedMs, castMs, toneMs, toneOnlyMs;
  double last = now();
  auto show = [&] {
    const double t = now(), dt = t - last;
    last = t;
    frame(dt);
    glfwSwapBuffers(window_);
    glFinish();
  };
  const int W = session_.options().width, H = session_.options().height;
  const double cx = W / 2.0, cy = H / 2.0;
  // The first frame: the map loads, the first rest frame is cast.
  while (input_.restRenders() == 0) {
    show();
    idle();
  }
  // Moving: a steady drag, 4 pixels a frame.
  input_.mouseButton(true, cx, cy, now());
  for (int i = 0; i < 60; ++i) {
    const double te = now();
    input_.mouseMove(cx + 4.0 * (i + 1), cy, te);
    const double t0 = now();
    show();
    glfwPollEvents();
    const double t1 = now();
    m.movingLatencyMs.push_back((t1 - te) * 1e3);
    m.movingFrameMs.push_back((t1 - t0) * 1e3);
    castMs.push_back(lastRenderMs_);
    toneMs.push_back(lastToneMs_);
    toneOnlyMs.push_back(lastToneOnlyMs_);
  }
  // Let go held still (no fling), five times over.
  double x = cx + 240.0;
  input_.mouseButton(false, x, cy, now() + 1.0);
  for (int rep = 0; rep < 5; ++rep) {
    // The rest job starts 0.15 s after the last move; an input right then meets a cast running.
    const long r0 = input_.restRenders();
    while (!rest_.active && input_.restRenders() == r0) {
      show();
      idle();
    }
    double te = now();
    if (rest_.active) {
      input_.mouseButton(true, x, cy, te);
      input_.mouseMove(x += 8.0, cy, te);
      show();
      contendedMs.push_back((now() - te) * 1e3);
      input_.mouseButton(false, x, cy, now() + 1.0);
    }
    // Now wait the rest frame out.
    const long before = input_.restRenders();
    while (input_.restRenders() == before) {
      show();
      idle();
    }
    m.restRenderMs.push_back(lastRenderMs_);
    // From full rest (the full-quality frame on screen), one small drag.
    te = now();
    input_.mouseButton(true, x, cy, te);
    input_.mouseMove(x += 8.0, cy, te);
    show();
    m.restLatencyMs.push_back((now() - te) * 1e3);
    input_.mouseButton(false, x, cy, now() + 1.0);
  }
  const auto mean = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  };
  const auto maxOf = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  };
  std::printf(
      "{\"width\": %d, \"height\": %d, \"moving_quality\": \"%s\", \"rest_quality\": \"%s\", "
      "\"moving_fps\": %.2f, \"moving_frame_ms_median\": %.1f, \"moving_cast_ms_median\": %.1f, "
      "\"moving_tonemap_upload_ms_median\": %.1f, \"moving_tonemap_ms_median\": %.1f, "
      "\"moving_latency_ms_median\": "
      "%.1f, \"moving_latency_ms_max\": %.1f, \"rest_cast_ms_median\": %.1f, "
      "\"rest_quality_fps\": %.2f, \"latency_from_rest_ms_median\": %.1f, "
      "\"latency_during_rest_cast_ms_median\": %.1f, \"latency_during_rest_cast_ms_max\": %.1f, "
      "\"seconds\": %.1f}\n",
      W, H, qualityName(input_.quality().moving).c_str(),
      qualityName(input_.quality().rest).c_str(), 1e3 / mean(m.movingFrameMs),
      median(m.movingFrameMs), median(castMs), median(toneMs), median(toneOnlyMs),
      median(m.movingLatencyMs),
      maxOf(m.movingLatencyMs),
      median(m.restRenderMs), 1e3 / median(m.restRenderMs), median(m.restLatencyMs),
      median(contendedMs), maxOf(contendedMs), now() - t00);
  std::fflush(stdout);
}

int Viewer::run() {
  open();
  if (opt_.bench) {
    bench();
    return 0;
  }
  double last = glfwGetTime(), fpsFrom = last;
  long fpsCasts = 0;
  const bool fixed = opt_.frames > 0;
  while (!quit_ && !glfwWindowShouldClose(window_)) {
    const double t = glfwGetTime();
    const double step = opt_.script ? 1.0 / opt_.script->fps : opt_.fixedStep;
    const double dt = fixed ? (framesShown_ == 0 ? 0.0 : step) : t - last;
    last = t;
    frame(dt);
    ++framesShown_;
    const bool lastFrame = fixed && framesShown_ >= opt_.frames;
    if (lastFrame && !opt_.screenshot.empty()) screenshot(opt_.screenshot);
    if (shotWanted_) {
      shotWanted_ = false;
      char stamp[32];
      const std::time_t tt = std::time(nullptr);
      std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&tt));
      const std::string name = "occ-view-" + session_.node().id + "-" + stamp + ".png";
      screenshot(name);
      message_ = "saved " + std::filesystem::absolute(name).string();
      messageUntil_ = glfwGetTime() + 5.0;
      std::cerr << "occ view: " << message_ << "\n";
    }
    glfwSwapBuffers(window_);
    if (lastFrame) {
      if (player_ && !player_->done())
        std::cerr << "occ view: " << opt_.script->file << ": at step " << player_->nextStep() + 1
                  << " of " << opt_.script->steps.size() << " after " << framesShown_
                  << " frames\n";
      break;
    }
    if (t - fpsFrom >= 0.5) {
      fps_ = double(casts_ - fpsCasts) / (t - fpsFrom);
      fpsFrom = t, fpsCasts = casts_;
    }
    if (player_ && player_->done() && player_->nextStep() < int(opt_.script->steps.size()) &&
        !stoppedReported_) {
      std::cerr << opt_.script->file << ": error: playback stopped after step "
                << player_->nextStep() << " of " << opt_.script->steps.size() << "\n";
      stoppedReported_ = true;
    }
    idle();
  }
  return failedSteps_ > 0 ? 1 : 0;
}

}  // namespace

int runViewer(std::shared_ptr<const Tour> tour, const ViewerOptions& options) {
  Viewer v(std::move(tour), options);
  return v.run();
}

}  // namespace occ::viewer
