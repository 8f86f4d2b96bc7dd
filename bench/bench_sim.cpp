// bench_sim: time of one simulated stereo pair of stewart-sim ([E1] goal: ≤ 20 ms per pair),
// rendered at random workspace poses of the reference rig (config/rig.yaml), single thread.
//   build/bin/bench_sim [--pairs 60] [--threads 1|2] [--png DIR]   (DIR: writes the first pair as PNG to look at)
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/pose_set.hpp"
#include "sim/simulator.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace stewart;
  int pairs = 60, threads = 1;
  std::string png;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--pairs") && i + 1 < argc) pairs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--png") && i + 1 < argc) png = argv[++i];
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
  }
  const sim::SimConfig cfg = sim::loadSimConfig(std::string(STEWART_SOURCE_DIR) + "/config/rig.yaml");
  const Geometry nominal = loadGeometry(cfg.files.platform);
  const auto t_setup = std::chrono::steady_clock::now();
  sim::Scene scene = sim::makeScene(cfg.files, cfg.scene, &nominal);
  sim::RenderOptions ro = cfg.render;
  ro.threads = threads;
  sim::StereoRenderer r(scene, ro);
  const double setup_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_setup).count();
  std::mt19937_64 rng(5);
  const std::vector<Pose> poses = randomWorkspacePoses(nominal, PoseSetSpec{}, pairs, rng);
  cv::Mat l, rt;
  std::vector<double> ms;
  sim::ViewInfo li, ri;
  double stage[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    r.render(poses[k], k, l, rt, &li, &ri);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    for (const sim::ViewInfo* v : {&li, &ri}) {
      stage[0] += v->ms_static;
      stage[1] += v->ms_paint;
      stage[2] += v->ms_blur;
      stage[3] += v->ms_noise;
    }
    if (k == 0 && !png.empty()) {
      cv::imwrite(png + "/sim_left.png", l);
      cv::imwrite(png + "/sim_right.png", rt);
      std::printf("dynamic region left %dx%d, right %dx%d\n", li.dynamic.width, li.dynamic.height, ri.dynamic.width,
                  ri.dynamic.height);
    }
  }
  std::sort(ms.begin(), ms.end());
  double sum = 0;
  for (double v : ms) sum += v;
  std::printf("bench_sim: %zu stereo pairs of %dx%d, %d thread(s) (static scene set-up %.0f ms)\n", ms.size(),
              scene.rig.left.width, scene.rig.left.height, threads, setup_ms);
  std::printf("  moving (a new pose every pair): mean %.2f ms, median %.2f ms, p90 %.2f ms, max %.2f ms (goal <= 20 ms)\n", sum / ms.size(),
              ms[ms.size() / 2], ms[ms.size() * 9 / 10], ms.back());
  // Holding still (a dwell of the schedule): the dynamic region is reused, only noise is new.
  std::vector<double> hold;
  for (int k = 0; k < pairs; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    r.render(poses.back(), 1000 + static_cast<std::uint64_t>(k), l, rt);
    hold.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(hold.begin(), hold.end());
  std::printf("  holding still: median %.2f ms per pair\n", hold[hold.size() / 2]);
  const double n = static_cast<double>(ms.size());
  std::printf("  per pair by stage: static copy %.2f, paint %.2f, blur + write back %.2f, noise + 8 bit %.2f ms\n",
              stage[0] / n, stage[1] / n, stage[2] / n, stage[3] / n);
  return 0;
}
