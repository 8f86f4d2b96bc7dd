// Writes the seed corpora of the harnesses (scripts/fuzz runs it; nothing binary is committed):
//   image_decode/  bot_core.image_t of every pixel format (GRAY, padded GRAY, LE_GRAY16, RGB, BGR,
//                  MJPEG with JPEG and with PNG payload) from a real camera image, and an images_t pair
//   lcm_messages/  selector byte + real leg_readings_t, command_t, pose_request_t, images_t, kinematic_params_t encodings
//   lcm_log/       an LCM log file (lcm::LogFile) holding those messages
//   config_files/  selector byte + the project's own files: a dataset CSV, config/platforms, config/targets,
//                  config/cameras, config/rig.yaml (the daemon configuration, with absolute paths)
//   ring_patch/    header bytes + grey patches of real targets (a rendered sheet of the project)
// Usage: fuzz_seeds SOURCE_DIR OUT_DIR
#include "kinematics/dataset.hpp"

#include <bot_core/image_t.hpp>
#include <bot_core/images_t.hpp>
#include <stewart/command_t.hpp>
#include <stewart/kinematic_params_t.hpp>
#include <stewart/leg_readings_t.hpp>
#include <stewart/pose_request_t.hpp>

#include <lcm/lcm-cpp.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using Blob = std::vector<std::uint8_t>;

namespace {

void write(const fs::path& p, const Blob& b) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

template <class Msg>
Blob encode(const Msg& m) {
  Blob b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

Blob withSelector(std::uint8_t sel, const Blob& b) {
  Blob out{sel};
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

Blob fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bot_core::image_t imageOf(const cv::Mat& m, int format, int pad = 0) {
  bot_core::image_t img{};
  img.utime = 1000;
  img.width = m.cols;
  img.height = m.rows;
  img.pixelformat = format;
  const int row = static_cast<int>(m.cols * m.elemSize());
  img.row_stride = row + pad;
  for (int r = 0; r < m.rows; ++r) {
    img.data.insert(img.data.end(), m.ptr<std::uint8_t>(r), m.ptr<std::uint8_t>(r) + row);
    img.data.insert(img.data.end(), static_cast<std::size_t>(pad), 0);
  }
  img.size = static_cast<std::int32_t>(img.data.size());
  return img;
}

bot_core::image_t compressedOf(const cv::Mat& m, const char* ext) {
  bot_core::image_t img = imageOf(m, bot_core::image_t::PIXEL_FORMAT_MJPEG);
  cv::imencode(ext, m, img.data);
  img.row_stride = 0;
  img.size = static_cast<std::int32_t>(img.data.size());
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fuzz_seeds SOURCE_DIR OUT_DIR\n";
    return 2;
  }
  const fs::path src = argv[1], out = argv[2];
  using bot_core::image_t;

  // --- images: a real camera image of opencv-doc, reduced to 64 × 48 -------------------------------
  const cv::Mat camera = cv::imread("/usr/share/doc/opencv-doc/examples/data/left01.jpg", cv::IMREAD_GRAYSCALE);
  if (camera.empty()) {
    std::cerr << "fuzz_seeds: /usr/share/doc/opencv-doc/examples/data/left01.jpg missing (Debian package opencv-doc)\n";
    return 1;
  }
  cv::Mat grey, bgr, rgb, grey16;
  cv::resize(camera, grey, cv::Size(64, 48), 0, 0, cv::INTER_AREA);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(grey, rgb, cv::COLOR_GRAY2RGB);
  grey.convertTo(grey16, CV_16U, 256.0);
  const std::vector<std::pair<std::string, image_t>> images = {
      {"gray", imageOf(grey, image_t::PIXEL_FORMAT_GRAY)},
      {"gray_padded", imageOf(grey, image_t::PIXEL_FORMAT_GRAY, 3)},
      {"le_gray16", imageOf(grey16, image_t::PIXEL_FORMAT_LE_GRAY16)},
      {"rgb", imageOf(rgb, image_t::PIXEL_FORMAT_RGB)},
      {"bgr", imageOf(bgr, image_t::PIXEL_FORMAT_BGR)},
      {"mjpeg_jpeg", compressedOf(grey, ".jpg")},
      {"mjpeg_png", compressedOf(grey, ".png")},
  };
  for (const auto& [name, img] : images) write(out / "image_decode" / (name + ".lcm"), encode(img));
  bot_core::images_t pair{};
  pair.utime = 1000;
  pair.n_images = 2;
  pair.image_types = {bot_core::images_t::LEFT, bot_core::images_t::RIGHT};
  pair.images = {images[0].second, images[5].second};
  write(out / "image_decode" / "images_pair.lcm", encode(pair));

  // --- the daemon's input messages ------------------------------------------------------------------
  stewart::leg_readings_t legs{};
  legs.utime = 1'700'000'000'000'000;
  legs.seq = 41;
  for (int i = 0; i < 6; ++i) legs.q_mm[i] = 10.0 + i;
  legs.controller_state = stewart::leg_readings_t::STATE_IDLE;
  legs.controller_message = "settled";
  stewart::command_t cmd{};
  cmd.utime = legs.utime;
  cmd.command = stewart::command_t::COMMAND_START;
  cmd.argument = "config/schedules/quick.yaml";
  cmd.sender = "fuzz_seeds";
  stewart::pose_request_t req{};
  req.utime = legs.utime;
  req.calibration_id = "seed";
  req.index = 3;
  req.total = 24;
  req.t_mm[2] = 520;
  req.leg_tolerance_mm = 0.05;
  write(out / "lcm_messages" / "leg_readings.bin", withSelector(0, encode(legs)));
  write(out / "lcm_messages" / "command.bin", withSelector(1, encode(cmd)));
  write(out / "lcm_messages" / "pose_request.bin", withSelector(2, encode(req)));
  write(out / "lcm_messages" / "images_view.bin", withSelector(3, encode(pair)));
  // The daemon's parameters as a controller decodes them: the paper+scale model with its k_i ([K2]).
  stewart::kinematic_params_t params{};
  params.utime = legs.utime;
  params.calibration_id = "cal-seed";
  params.source = stewart::kinematic_params_t::SOURCE_IDENTIFIED;
  params.platform = "reference";
  params.model = "paper+scale";
  for (int i = 0; i < 6; ++i) {
    params.initial_offsets_mm[i] = 485.9;
    params.actuator_scale[i] = 1e-3 * (i - 2.5);
    params.actuator_scale_std_dev[i] = 2e-5;
  }
  params.r_a_mm = 200;
  params.n_poses = 72;
  write(out / "lcm_messages" / "kinematic_params.bin", withSelector(4, encode(params)));

  // --- an LCM log of them ---------------------------------------------------------------------------
  fs::create_directories(out / "lcm_log");
  {
    lcm::LogFile log((out / "lcm_log" / "session.lcm").string(), "w");
    const std::vector<std::pair<std::string, Blob>> events = {
        {"STEWART_LEGS", encode(legs)}, {"STEWART_COMMAND", encode(cmd)}, {"STEREO", encode(pair)}};
    std::int64_t t = legs.utime;
    for (const auto& [channel, data] : events) {
      lcm::LogEvent ev{};
      ev.timestamp = t += 2000;
      ev.channel = channel;
      ev.datalen = static_cast<std::int32_t>(data.size());
      ev.data = const_cast<std::uint8_t*>(data.data());
      log.writeEvent(&ev);
    }
  }

  // --- the project's files --------------------------------------------------------------------------
  stewart::Dataset d;  // written by the project's own writer (the format `stewart identify` reads)
  for (int k = 0; k < 3; ++k) {
    stewart::Sample s;
    for (int i = 0; i < 6; ++i) s.q(i) = 1.5 * (i + 1) - k;
    s.measured.t = {0.1 * k, -0.2, 520.0 + k};
    s.measured.angles = {0.01 * k, -0.005, 0.02};
    (k < 2 ? d.calibration : d.validation).push_back(s);
  }
  const std::string csv = stewart::datasetToCsv(d);
  write(out / "config_files" / "dataset.csv", withSelector(0, Blob(csv.begin(), csv.end())));
  for (const auto& p : fs::directory_iterator(src / "config" / "platforms"))
    if (p.path().extension() == ".yaml") write(out / "config_files" / ("platform_" + p.path().filename().string()), withSelector(1, fileBytes(p)));
  for (const auto& p : fs::directory_iterator(src / "config" / "targets"))
    write(out / "config_files" / ("layout_" + p.path().filename().string()), withSelector(2, fileBytes(p)));
  for (const auto& p : fs::directory_iterator(src / "config" / "cameras"))
    write(out / "config_files" / ("stereo_" + p.path().filename().string()), withSelector(3, fileBytes(p)));
  {
    // The daemon configuration with its relative paths made absolute (the fuzzed file lives in /tmp).
    const Blob rig = fileBytes(src / "config" / "rig.yaml");
    std::string text(rig.begin(), rig.end());
    text = std::regex_replace(text, std::regex("(platform|stereo_calibration|target_layout|schedule): ([a-z])"),
                              "$1: " + (src / "config").string() + "/$2");
    write(out / "config_files" / "rig.yaml", withSelector(4, Blob(text.begin(), text.end())));
  }

  // --- ring target patches: crops of a sheet the project renders (stewart targets generate) --------
  const fs::path sheet = out / "sheet.png";
  const cv::Mat sheet_img = cv::imread(sheet.string(), cv::IMREAD_GRAYSCALE);
  if (!sheet_img.empty()) {
    int k = 0;
    for (int y = 0; y + 64 <= sheet_img.rows && k < 12; y += sheet_img.rows / 4)
      for (int x = 0; x + 64 <= sheet_img.cols && k < 12; x += sheet_img.cols / 3, ++k) {
        cv::Mat patch;
        cv::resize(sheet_img(cv::Rect(x, y, std::min(sheet_img.cols - x, 160), std::min(sheet_img.rows - y, 160))),
                   patch, cv::Size(64, 64), 0, 0, cv::INTER_AREA);
        Blob b{static_cast<std::uint8_t>(64 - 16), static_cast<std::uint8_t>(k % 2), 32, 32, 20, 18, 0};
        b.insert(b.end(), patch.data, patch.data + patch.total());
        write(out / "ring_patch" / ("sheet_" + std::to_string(k) + ".bin"), b);
      }
  }
  std::cout << "fuzz_seeds: corpora written to " << out.string() << "\n";
  return 0;
}
