#include "common/rig_wiring.hpp"

namespace stewart {
namespace {

void readString(const yaml::Ctx& c, const char* key, std::string& value) {
  if (c.has(key)) value = c.child(key).string();
}

}  // namespace

RigWiring readRigWiring(const yaml::Ctx& root) {
  RigWiring w;
  readString(root, "lcm_url", w.lcm_url);
  if (root.has("lcm_url_legs")) {
    w.legs_lcm_url = root.child("lcm_url_legs").string();
    if (*w.legs_lcm_url == w.lcm_url)
      root.child("lcm_url_legs").fail("must differ from lcm_url (another port), or be left out");
  }
  if (root.has("channels")) {
    const yaml::Ctx c = root.child("channels");
    Channels& ch = w.channels;
    readString(c, "stereo", ch.stereo);
    readString(c, "left", ch.left);
    readString(c, "right", ch.right);
    readString(c, "legs", ch.legs);
    readString(c, "pose", ch.pose);
    readString(c, "detections", ch.detections);
    readString(c, "status", ch.status);
    readString(c, "detect_status", ch.detect_status);
    readString(c, "pose_request", ch.pose_request);
    readString(c, "schedule_status", ch.schedule_status);
    readString(c, "params", ch.params);
    readString(c, "command", ch.command);
  }
  if (root.has("input") && root.child("input").has("mode")) {
    const yaml::Ctx m = root.child("input").child("mode");
    const std::string mode = m.string();
    if (mode == "images_t") w.input_mode = InputMode::ImagesT;
    else if (mode == "image_pair") w.input_mode = InputMode::ImagePair;
    else if (mode == "detections") w.input_mode = InputMode::Detections;
    else m.fail("must be images_t (one bot_core.images_t per pair), image_pair (two image_t channels) or detections "
                "(stewart.stereo_detections_t from `stewart-calibd --role detect`), got '" + mode + "'");
  }
  w.image_layout = w.input_mode == InputMode::Detections ? InputMode::ImagesT : w.input_mode;
  if (root.has("input") && root.child("input").has("images")) {
    const yaml::Ctx m = root.child("input").child("images");
    const std::string layout = m.string();
    if (w.input_mode != InputMode::Detections) m.fail("only with input.mode: detections (else input.mode is the layout)");
    if (layout == "images_t") w.image_layout = InputMode::ImagesT;
    else if (layout == "image_pair") w.image_layout = InputMode::ImagePair;
    else m.fail("must be images_t or image_pair (how the cameras send the images the detect role reads), got '" +
                layout + "'");
  }
  return w;
}

}  // namespace stewart
