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
    else m.fail("must be images_t (one bot_core.images_t per pair) or image_pair (two image_t channels), got '" + mode + "'");
  }
  return w;
}

}  // namespace stewart
