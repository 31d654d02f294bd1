// The viewer's window: the GLFW lifetime (the window, the OpenGL context, Dear ImGui's backends),
// input callbacks and the loop. The rest of the class is in the files viewer.hpp names.
#include "src/viewer/viewer.hpp"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <ctime>
#include <filesystem>
#include <iostream>

namespace occ::viewer {

namespace {

std::string g_glfwError;  // the last GLFW error, for the one-line "no display" message

// The key without its modifiers (occ::viewer::applyModifiers adds them).
Key mapKey(int key) {
  switch (key) {
    case GLFW_KEY_LEFT:
      return Key::Left;
    case GLFW_KEY_RIGHT:
      return Key::Right;
    case GLFW_KEY_UP:
      return Key::Up;
    case GLFW_KEY_DOWN:
      return Key::Down;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
      return Key::ZoomIn;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
      return Key::ZoomOut;
    case GLFW_KEY_F:
      return Key::Fullscreen;
    case GLFW_KEY_S:
      return Key::Screenshot;
    case GLFW_KEY_ESCAPE:
      return Key::Quit;
    case GLFW_KEY_1:
      return Key::SamplingPoint;
    case GLFW_KEY_2:
      return Key::SamplingU;
    case GLFW_KEY_3:
      return Key::SamplingV;
    case GLFW_KEY_4:
      return Key::SamplingBilinear;
    case GLFW_KEY_5:
      return Key::SamplingBicubic;
    case GLFW_KEY_D:
      return Key::ToggleDuplication;
    case GLFW_KEY_G:
      return Key::CycleSupersamples;
    case GLFW_KEY_Q:
      return Key::ToggleLiveQuality;
    case GLFW_KEY_RIGHT_BRACKET:
      return Key::ExposureUp;
    case GLFW_KEY_LEFT_BRACKET:
      return Key::ExposureDown;
    case GLFW_KEY_0:
      return Key::ExposureReset;
    case GLFW_KEY_H:
      return Key::ToggleHud;
    case GLFW_KEY_TAB:
      return Key::FocusNext;
    case GLFW_KEY_ENTER:
    case GLFW_KEY_KP_ENTER:
      return Key::Activate;
    case GLFW_KEY_L:
      return Key::AddLink;
    case GLFW_KEY_I:
      return Key::AddInfo;
    case GLFW_KEY_DELETE:
    case GLFW_KEY_BACKSPACE:
      return Key::DeleteHotspot;
    case GLFW_KEY_V:
      return Key::SetStartView;
    case GLFW_KEY_N:
      return Key::SetNorth;
    case GLFW_KEY_Z:
      return Key::Undo;
    case GLFW_KEY_Y:
      return Key::Redo;
    default:
      return Key(-1);
  }
}

}  // namespace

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

  initGl();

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
    deleteGl();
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
    // The edit mode first: a press on a hotspot drags it.
    if (v->edit_ && v->edit_->mouseButton(action == GLFW_PRESS, x * s, y * s, glfwGetTime()))
      return;
    v->input_.mouseButton(action == GLFW_PRESS, x * s, y * s, glfwGetTime());
  });
  glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
    Viewer* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    const double s = v->scale();
    if (v->edit_ && v->edit_->mouseMove(x * s, y * s, glfwGetTime())) return;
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
    const bool down = action == GLFW_PRESS;
    // While an ImGui text box has the keyboard, key presses are its own: typing "s" there takes
    // no screenshot. Releases still come through, so that no held key sticks.
    if (down && v->imgui_ && ImGui::GetIO().WantCaptureKeyboard) return;
    const Key base = mapKey(key);
    if (int(base) < 0) return;
    const std::optional<Key> k =
        applyModifiers(base, Mods{(mods & GLFW_MOD_CONTROL) != 0, (mods & GLFW_MOD_SHIFT) != 0});
    if (!k) return;
    if (v->edit_ && v->edit_->key(*k, down)) {
      if (v->edit_->box() != EditMode::Box::None) v->input_.setHudVisible(true);  // the box shows
      return;
    }
    v->act(v->input_.key(*k, down));
  });
  glfwSetFramebufferSizeCallback(window_, [](GLFWwindow* w, int fw, int fh) {
    if (fw > 0 && fh > 0) static_cast<Viewer*>(glfwGetWindowUserPointer(w))->input_.resize(fw, fh);
  });
}

void Viewer::act(WindowAction a) {
  switch (a) {
    case WindowAction::Quit:
      quit_ = true;
      break;
    case WindowAction::Fullscreen:
      toggleFullscreen();
      break;
    case WindowAction::Screenshot:
      shotWanted_ = true;
      break;
    case WindowAction::None:
      break;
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

// One frame: time, input, ray cast if planned, tone map, draw.
void Viewer::frame(double dt) {
  syncEdits();
  if (player_ && !player_->done()) {
    // The script's clock is its own (1 / fps a frame); input still turns the view meanwhile.
    for (const StepResult& r : player_->advanceFrame()) {
      if (r.ok) continue;
      ++failedSteps_;
      const Step& step = opt_.script->steps[std::size_t(r.index)];
      std::cerr << stepPlace(*opt_.script, step) << ": error: " << step.name << ": " << r.message
                << "\n";
    }
    input_.update(dt, false);
  } else {
    input_.update(dt);
  }
  collectRestJob();
  const FramePlan plan = input_.plan();
  // The GPU renderer draws the rest frame in line: no background job.
  const bool inBackground = !gpu_ && plan.render && plan.atRest && opt_.frames == 0 &&
                            (rest_.active || startRestJob(plan));
  if (plan.render && !inBackground) {
    // Not at rest: a rest cast in flight is for a view that is gone; it gives the cores back.
    if (rest_.active) rest_.cancel = true;
    const double t0 = now();
    bool mapMissing = false, sharp = true, settled = false;
    shownGpu_ = gpu_ && castGpu(plan, mapMissing, sharp, settled);
    if (!shownGpu_) {
      const SessionRenderInfo info = lastInfo_ = session_.render(plan.options, frame_);
      mapMissing = info.mapMissing;
      sharp = info.sharp;
      // A failed tile is said once.
      for (const std::string& e : info.tileErrors) std::cerr << "occ view: " << e << "\n";
    }
    lastRenderMs_ = (now() - t0) * 1e3;
    lastAtRest_ = plan.atRest;
    ++casts_;
    // Drawn coarser while tiles load: cast again until sharp, or until nothing more can come.
    input_.rendered(plan, !mapMissing && (sharp || settled));
    frameDirty_ = !shownGpu_;
  }
  upload();
  draw();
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

int runViewer(std::shared_ptr<const Tour> tour, const ViewerOptions& options) {
  Viewer v(std::move(tour), options);
  return v.run();
}

}  // namespace occ::viewer
