// stewart.kinematic_params_t carries the error model identified and the per-leg actuator scale factors k_i of
// `paper+scale` ([K2]: leg length = S_i + q_i·(1 + k_i)); they round-trip, and the hardened decode refuses an
// impossible length of the `model` string like every other string.
#include <stewart/kinematic_params_t.hpp>

#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

namespace {

std::vector<std::uint8_t> encode(const stewart::kinematic_params_t& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

stewart::kinematic_params_t identified() {
  stewart::kinematic_params_t m{};
  m.utime = 1'765'000'000'000'000LL;
  m.calibration_id = "cal-1";
  m.source = stewart::kinematic_params_t::SOURCE_IDENTIFIED;
  m.platform = "reference";
  m.model = "paper+scale";
  for (int i = 0; i < 6; ++i) {
    m.initial_offsets_mm[i] = 485.9 + i;
    m.actuator_scale[i] = 1e-3 * (i - 2.5) + 1e-17 * i;  // bit patterns, not only round numbers
    m.actuator_scale_std_dev[i] = 1.5e-5 * (i + 1);
  }
  for (int k = 0; k < 42; ++k) m.delta_zeta_mm[k] = 0.01 * (k - 21);
  m.n_poses = 72;
  m.after_mean_mm = 0.0043;
  return m;
}

}  // namespace

TEST_CASE("kinematic_params_t round-trips the model name and the k_i with their standard deviations", "[lcmtypes]") {
  const stewart::kinematic_params_t m = identified();
  const auto b = encode(m);
  stewart::kinematic_params_t out{};
  REQUIRE(out.decode(b.data(), 0, static_cast<int>(b.size())) == static_cast<int>(b.size()));
  CHECK(out.model == "paper+scale");
  for (int i = 0; i < 6; ++i) {
    CHECK(out.actuator_scale[i] == m.actuator_scale[i]);  // bit-identical
    CHECK(out.actuator_scale_std_dev[i] == m.actuator_scale_std_dev[i]);
    CHECK(out.initial_offsets_mm[i] == m.initial_offsets_mm[i]);
  }
  for (int k = 0; k < 42; ++k) CHECK(out.delta_zeta_mm[k] == m.delta_zeta_mm[k]);
  CHECK(out.n_poses == 72);
  CHECK(out.after_mean_mm == m.after_mean_mm);
  // The nominal parameters: no model, zero k_i (an empty LCM string is its NUL, length 1, not refused).
  stewart::kinematic_params_t nominal{};
  nominal.platform = "reference";
  const auto bn = encode(nominal);
  REQUIRE(out.decode(bn.data(), 0, static_cast<int>(bn.size())) == static_cast<int>(bn.size()));
  CHECK(out.model.empty());
  for (int i = 0; i < 6; ++i) CHECK(out.actuator_scale[i] == 0.0);
}

TEST_CASE("kinematic_params_t: an impossible length of the model string is refused, not thrown", "[lcmtypes][bad-input]") {
  const stewart::kinematic_params_t m = identified();
  const auto good = encode(m);
  // model's length field: fingerprint 8, utime 8, calibration_id 4 + 6, source 1, platform 4 + 10,
  // B_i and A_i 2 × 18 × 8, S_i 6 × 8, r_a 8, delta_zeta and std_dev 2 × 42 × 8.
  const std::size_t at = 8 + 8 + (4 + 6) + 1 + (4 + 10) + 2 * 18 * 8 + 6 * 8 + 8 + 2 * 42 * 8;
  auto be32 = [&](const std::vector<std::uint8_t>& b) {
    return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) | (std::uint32_t{b[at + 2]} << 8) | b[at + 3];
  };
  REQUIRE(be32(good) == 12u);  // "paper+scale" + NUL: the offset is right
  for (const std::uint32_t len : {0u, 0xFFFFFFFFu, 0x80000000u, 0x7FFFFFFFu}) {
    auto bad = good;
    for (int i = 0; i < 4; ++i) bad[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(len >> (24 - 8 * i));
    INFO("length field " << static_cast<std::int32_t>(len));
    stewart::kinematic_params_t out{};
    int r = 0;
    CHECK_NOTHROW(r = out.decode(bad.data(), 0, static_cast<int>(bad.size())));
    CHECK(r == -1);
  }
  // Cut off inside the k_i: refused.
  stewart::kinematic_params_t out{};
  CHECK(out.decode(good.data(), 0, static_cast<int>(at + 4 + 12 + 20)) == -1);
}
