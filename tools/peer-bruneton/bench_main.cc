// Timing harness for Eric Bruneton's precomputed_atmospheric_scattering demo.
// Not part of the upstream project. It replaces demo_main.cc: it creates the
// upstream Demo (which creates the GLUT window and runs Model::Init, i.e. the
// precomputation), then renders the default view at one or more window sizes,
// timing each frame (Demo::HandleRedisplayEvent + glFinish) with
// std::chrono::steady_clock.
//
// Usage:
//   bench [--sizes 1024x576,1280x720] [--frames 10] [--warmup 2]
//         [--screenshot PATH] [--screenshot-size 1280x720]
//         [--help-text on|off|both] [--rounds 3] [--settle 3]
// After the precomputation it renders untimed frames for --settle seconds, then
// does --rounds rounds; each round visits every size and, per size and help
// variant, draws --warmup untimed + --frames timed frames. Per-round results
// are printed as '#' lines; a block during which other processes used more
// than 10% of one CPU is flagged CONTENDED and left out of the final lines,
// which summarise the remaining rounds:
//   bruneton WxH min X ms median Y ms frames N   (N = clean rounds * frames)
// "bruneton WxH ..." lines are the default view (help text overlay on, as the
// demo starts); "bruneton-nohelp WxH ..." lines are the same view with the
// help overlay hidden (as after pressing 'h').

#include <glad/glad.h>
#include <GL/freeglut.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

// The Demo event handlers are private; expose them to this harness only, so
// that frames can be drawn deterministically without glutMainLoop.
#define private public
#include "atmosphere/demo/demo.h"
#undef private

using atmosphere::demo::Demo;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

bool ParseSize(const std::string& s, int* w, int* h) {
  return std::sscanf(s.c_str(), "%dx%d", w, h) == 2 && *w > 0 && *h > 0;
}

std::vector<std::pair<int, int>> ParseSizes(const std::string& s) {
  std::vector<std::pair<int, int>> sizes;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    int w, h;
    if (!ParseSize(item, &w, &h)) {
      std::fprintf(stderr, "bad size '%s'\n", item.c_str());
      std::exit(2);
    }
    sizes.emplace_back(w, h);
  }
  return sizes;
}

// Resizes the GLUT window and pumps events until the window (and thus the
// default framebuffer) has the requested size. GLUT then calls the Demo's
// reshape callback; we call HandleReshapeEvent again to be sure the viewport
// and 'view_from_clip' match the requested size.
bool ResizeWindow(Demo* demo, int w, int h) {
  glutReshapeWindow(w, h);
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < deadline) {
    glutMainLoopEvent();
    if (glutGet(GLUT_WINDOW_WIDTH) == w && glutGet(GLUT_WINDOW_HEIGHT) == h) {
      break;
    }
  }
  if (glutGet(GLUT_WINDOW_WIDTH) != w || glutGet(GLUT_WINDOW_HEIGHT) != h) {
    return false;
  }
  glUseProgram(demo->program());
  demo->HandleReshapeEvent(w, h);
  GLint viewport[4];
  glGetIntegerv(GL_VIEWPORT, viewport);
  return viewport[2] == w && viewport[3] == h;
}

// Busy CPU time of the whole machine (all CPUs, from /proc/stat), in ms.
double MachineBusyMs() {
  std::ifstream f("/proc/stat");
  std::string cpu;
  long long v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  f >> cpu;
  for (long long& x : v) f >> x;
  // user nice system idle iowait irq softirq steal
  const long long busy = v[0] + v[1] + v[2] + v[5] + v[6] + v[7];
  return busy * 1000.0 / sysconf(_SC_CLK_TCK);
}

// CPU time used by this process (all threads, incl. llvmpipe's), in ms.
double ProcessCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1000.0 + ts.tv_nsec / 1e6;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double DrawFrame(Demo* demo) {
  const auto t0 = Clock::now();
  demo->HandleRedisplayEvent();  // full screen quad + help text + swap
  glFinish();
  return Ms(Clock::now() - t0);
}

bool SavePpm(const std::string& path, int w, int h, GLenum buffer,
             double* mean) {
  std::vector<unsigned char> pixels(static_cast<size_t>(w) * h * 3);
  glReadBuffer(buffer);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
  double sum = 0.0;
  for (unsigned char c : pixels) sum += c;
  *mean = sum / pixels.size();
  if (*mean == 0.0) return false;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  std::fprintf(f, "P6\n%d %d\n255\n", w, h);
  for (int y = h - 1; y >= 0; --y) {
    std::fwrite(&pixels[static_cast<size_t>(y) * w * 3], 1, w * 3, f);
  }
  std::fclose(f);
  return true;
}

}  // anonymous namespace

int main(int argc, char** argv) {
  glutInit(&argc, argv);
  std::string sizes_arg = "1024x576,1280x720";
  int frames = 10;
  int warmup = 2;
  std::string screenshot;
  int shot_w = 1280, shot_h = 720;
  std::string help_text = "both";
  int rounds = 3;
  double settle_s = 3.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--sizes" && has_value) {
      sizes_arg = argv[++i];
    } else if (a == "--frames" && has_value) {
      frames = std::atoi(argv[++i]);
    } else if (a == "--warmup" && has_value) {
      warmup = std::atoi(argv[++i]);
    } else if (a == "--screenshot" && has_value) {
      screenshot = argv[++i];
    } else if (a == "--rounds" && has_value) {
      rounds = std::atoi(argv[++i]);
    } else if (a == "--settle" && has_value) {
      settle_s = std::atof(argv[++i]);
    } else if (a == "--help-text" && has_value) {
      help_text = argv[++i];
    } else if (a == "--screenshot-size" && has_value) {
      if (!ParseSize(argv[++i], &shot_w, &shot_h)) return 2;
    } else {
      std::fprintf(stderr,
          "usage: %s [--sizes WxH[,WxH...]] [--frames N] [--warmup N] "
          "[--screenshot PATH] [--screenshot-size WxH] "
          "[--help-text on|off|both] [--rounds R] [--settle SECONDS]\n",
          argv[0]);
      return 2;
    }
  }
  if (frames < 1 || warmup < 0 || rounds < 1) return 2;
  const auto sizes = ParseSizes(sizes_arg);

  glutInitDisplayMode(GLUT_RGBA | GLUT_DOUBLE);
  glutSetOption(GLUT_ACTION_ON_WINDOW_CLOSE, GLUT_ACTION_CONTINUE_EXECUTION);

  // Demo's constructor creates the window and the GL context, loads GL with
  // glad, compiles the shaders and runs Model::Init (the precomputation).
  const auto t_init = Clock::now();
  std::unique_ptr<Demo> demo(new Demo(sizes[0].first, sizes[0].second));
  glFinish();
  const double init_s = Ms(Clock::now() - t_init) / 1000.0;
  std::printf("GL_RENDERER: %s\n", glGetString(GL_RENDERER));
  std::printf("GL_VERSION: %s\n", glGetString(GL_VERSION));
  std::printf("bruneton precompute %.1f s (Demo construction: window, "
              "shaders, Model::Init with 4 scattering orders)\n", init_s);
  std::fflush(stdout);

  bool shot_done = screenshot.empty();
  std::vector<int> variants;
  if (help_text != "off") variants.push_back(1);  // help overlay on
  if (help_text != "on") variants.push_back(0);   // help overlay off
  // all_times[v][s]: timed frames of variant v at size s, over all rounds.
  std::vector<std::vector<std::vector<double>>> all_times(
      2, std::vector<std::vector<double>>(sizes.size()));
  // Same, but only for blocks where other processes used < 10% of one CPU.
  std::vector<std::vector<std::vector<double>>> clean_times = all_times;
  std::vector<std::vector<int>> clean_blocks(
      2, std::vector<int>(sizes.size(), 0));

  // Settle: llvmpipe/host behaviour right after the long precomputation is
  // not representative; render (untimed) for a while first.
  {
    if (!ResizeWindow(demo.get(), sizes[0].first, sizes[0].second)) return 1;
    const auto t0 = Clock::now();
    int n = 0;
    while (Ms(Clock::now() - t0) < settle_s * 1000.0) {
      DrawFrame(demo.get());
      ++n;
    }
    std::printf("# settle: %d untimed frames in %.1f s at %dx%d\n", n,
                Ms(Clock::now() - t0) / 1000.0, sizes[0].first,
                sizes[0].second);
  }

  for (int round = 0; round < rounds; ++round) {
    for (size_t si = 0; si < sizes.size(); ++si) {
      const int w = sizes[si].first, h = sizes[si].second;
      if (!ResizeWindow(demo.get(), w, h)) {
        std::fprintf(stderr, "could not resize window to %dx%d (got %dx%d)\n",
                     w, h, glutGet(GLUT_WINDOW_WIDTH),
                     glutGet(GLUT_WINDOW_HEIGHT));
        return 1;
      }
      for (int variant : variants) {
        demo->show_help_ = variant == 1;
        const char* label = variant == 1 ? "bruneton" : "bruneton-nohelp";
        for (int i = 0; i < warmup; ++i) DrawFrame(demo.get());
        std::vector<double> times;
        const double busy0 = MachineBusyMs(), own0 = ProcessCpuMs();
        const auto wall0 = Clock::now();
        for (int i = 0; i < frames; ++i) {
          times.push_back(DrawFrame(demo.get()));
        }
        const double wall = Ms(Clock::now() - wall0);
        const double own = ProcessCpuMs() - own0;
        const double other = MachineBusyMs() - busy0 - own;
        all_times[variant][si].insert(all_times[variant][si].end(),
                                      times.begin(), times.end());
        const bool clean = other < 0.10 * wall;
        if (clean) {
          clean_times[variant][si].insert(clean_times[variant][si].end(),
                                          times.begin(), times.end());
          ++clean_blocks[variant][si];
        }
        // Per-round line, with a contention check: CPU used by other
        // processes (incl. Xvfb, which receives the presented frames).
        std::printf("# round %d %s %dx%d min %.1f median %.1f ms; wall %.0f "
                    "ms, this process cpu %.0f ms, other processes cpu ~%.0f "
                    "ms%s; frames:", round + 1, label, w, h,
                    *std::min_element(times.begin(), times.end()),
                    Median(times), wall, own, other > 0 ? other : 0.0,
                    clean ? "" : " (CONTENDED, excluded)");
        for (double t : times) std::printf(" %.1f", t);
        std::printf("\n");
        std::fflush(stdout);
      }
      demo->show_help_ = true;

      if (!shot_done && w == shot_w && h == shot_h) {
        DrawFrame(demo.get());
        double mean = 0.0;
        bool ok = SavePpm(screenshot, w, h, GL_FRONT, &mean);
        const char* which = "GL_FRONT";
        if (!ok) {
          ok = SavePpm(screenshot, w, h, GL_BACK, &mean);
          which = "GL_BACK";
        }
        std::printf("# screenshot %s (%dx%d, default view, read from %s, "
                    "mean value %.1f)%s\n", screenshot.c_str(), w, h, which,
                    mean, ok ? "" : " FAILED");
        shot_done = true;
      }
    }
  }
  if (!shot_done) {
    std::fprintf(stderr, "screenshot size %dx%d not among --sizes\n",
                 shot_w, shot_h);
  }

  // Summary over the uncontended rounds (all rounds if none was clean).
  for (int variant : variants) {
    for (size_t si = 0; si < sizes.size(); ++si) {
      const bool any_clean = clean_blocks[variant][si] > 0;
      const auto& t =
          any_clean ? clean_times[variant][si] : all_times[variant][si];
      std::printf("%s %dx%d min %.1f ms median %.1f ms frames %d"
                  "  (%d/%d uncontended rounds%s)\n",
                  variant == 1 ? "bruneton" : "bruneton-nohelp",
                  sizes[si].first, sizes[si].second,
                  *std::min_element(t.begin(), t.end()), Median(t),
                  static_cast<int>(t.size()), clean_blocks[variant][si],
                  rounds, any_clean ? "" : "; none clean, all rounds used");
    }
  }
  return 0;
}
