#include "sim/depth_models/stereo_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace stride::depth {
namespace {

// small, fast, seedable generator (splitmix64 seeding a xoshiro256+ state)
class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    for (auto& s : state_) s = SplitMix(seed);
  }
  // uniform in [0, 1)
  double Uniform() { return (Next() >> 11) * 0x1.0p-53; }
  // standard normal (Box-Muller, one value per call is enough here)
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  static std::uint64_t SplitMix(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t Next() {
    const std::uint64_t result = state_[0] + state_[3];
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }
  std::uint64_t state_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

struct Vec3 {
  double x, y, z;
};
inline Vec3 Sub(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// cosine of the angle between the viewing ray and the surface normal at (u, v), or -1
// when the neighbourhood has no valid depth to estimate a normal from
double IncidenceCosine(const hal::DepthImageView& img, const hal::PinholeIntrinsics& k, int u, int v) {
  auto point = [&](int uu, int vv, float z) {
    return Vec3{z * (uu - k.cx) / k.fx, z * (vv - k.cy) / k.fy, static_cast<double>(z)};
  };
  const float z = img.At(u, v);
  const Vec3 p = point(u, v, z);
  // one-sided differences on the side with the smaller depth jump, so that a depth
  // discontinuity next to the pixel does not pass for a grazing surface
  auto tangent = [&](int du, int dv, Vec3* t) {
    const int ua = u - du, va = v - dv, ub = u + du, vb = v + dv;
    const bool a_ok = ua >= 0 && va >= 0 && hal::IsValidDepth(img.At(ua, va));
    const bool b_ok = ub < img.width && vb < img.height && hal::IsValidDepth(img.At(ub, vb));
    if (!a_ok && !b_ok) return false;
    const float za = a_ok ? img.At(ua, va) : 0.0f, zb = b_ok ? img.At(ub, vb) : 0.0f;
    if (b_ok && (!a_ok || std::abs(zb - z) <= std::abs(z - za))) {
      *t = Sub(point(ub, vb, zb), p);
    } else {
      *t = Sub(p, point(ua, va, za));
    }
    return true;
  };
  Vec3 tu, tv;
  if (!tangent(1, 0, &tu) || !tangent(0, 1, &tv)) return -1.0;
  const Vec3 n = Cross(tu, tv);
  const double nn = Dot(n, n), pp = Dot(p, p);
  if (nn <= 0.0 || pp <= 0.0) return -1.0;
  return std::abs(Dot(n, p)) / std::sqrt(nn * pp);
}

}  // namespace

void ValidateStereoNoiseConfig(const StereoNoiseConfig& c) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("stereo_noise: " + m); };
  if (!(c.baseline_m > 0.0)) fail("baseline_m must be > 0 (D435: 0.050)");
  if (!(c.sigma_disparity_px >= 0.0)) fail("sigma_disparity_px must be >= 0 (D435: 0.08)");
  if (!(c.disparity_step_px >= 0.0)) fail("disparity_step_px must be >= 0 (0 disables)");
  if (!(c.min_range_m >= 0.0 && c.max_range_m > c.min_range_m)) {
    fail("need 0 <= min_range_m < max_range_m");
  }
  if (!(c.grazing_ramp_start_deg >= 0.0 && c.grazing_ramp_start_deg <= c.max_incidence_deg &&
        c.max_incidence_deg <= 90.0)) {
    fail("need 0 <= grazing_ramp_start_deg <= max_incidence_deg <= 90");
  }
  if (!(c.random_dropout_probability >= 0.0 && c.random_dropout_probability <= 1.0)) {
    fail("random_dropout_probability must be in [0, 1]");
  }
}

bool ApplyStereoNoise(const StereoNoiseConfig& config, const hal::PinholeIntrinsics& k,
                      const hal::DepthImageView& ideal, const hal::MutableDepthView& out, std::uint64_t frame_seed,
                      StereoNoiseStats* stats) {
  if (ideal.width != k.width || ideal.height != k.height || out.width != k.width || out.height != k.height ||
      ideal.data == nullptr || out.data == nullptr) {
    return false;
  }
  StereoNoiseStats s;
  Rng rng(config.seed * 0x9e3779b97f4a7c15ULL ^ (frame_seed + 0x632be59bd9b4e019ULL));
  const double fb = k.fx * config.baseline_m;  // [px m]
  const double cos_ramp = std::cos(config.grazing_ramp_start_deg * M_PI / 180.0);
  const double cos_max = std::cos(config.max_incidence_deg * M_PI / 180.0);
  const double step = config.disparity_step_px;

  for (int v = 0; v < k.height; ++v) {
    // right-to-left scan: the second imager at +B sees column u at u_r = u - d; a pixel
    // is hidden from it when some pixel to its right maps at or left of u_r there
    double min_u_right = std::numeric_limits<double>::infinity();
    for (int u = k.width - 1; u >= 0; --u) {
      const float z = ideal.At(u, v);
      float& result = out.At(u, v);
      result = 0.0f;
      if (!hal::IsValidDepth(z)) continue;
      ++s.input_valid;
      const double d = fb / z;
      const double u_right = u - d;
      const bool shadowed = config.stereo_shadow && (u_right >= min_u_right || u_right < -0.5);
      min_u_right = std::min(min_u_right, u_right);

      if (z < config.min_range_m || z > config.max_range_m) {
        ++s.dropped_range;
        continue;
      }
      if (config.max_incidence_deg < 90.0) {
        const double c = IncidenceCosine(ideal, k, u, v);
        if (c >= 0.0 && c < cos_ramp) {
          const double p_drop = c <= cos_max ? 1.0 : (cos_ramp - c) / std::max(cos_ramp - cos_max, 1e-12);
          if (p_drop >= 1.0 || rng.Uniform() < p_drop) {
            ++s.dropped_grazing;
            continue;
          }
        }
      }
      if (shadowed) {
        ++s.dropped_shadow;
        continue;
      }
      if (config.random_dropout_probability > 0.0 && rng.Uniform() < config.random_dropout_probability) {
        ++s.dropped_random;
        continue;
      }
      double d_noisy = d + config.sigma_disparity_px * rng.Normal();
      if (step > 0.0) d_noisy = std::round(d_noisy / step) * step;
      const double z_noisy = d_noisy > 0.0 ? fb / d_noisy : 0.0;
      if (!(z_noisy >= config.min_range_m && z_noisy <= config.max_range_m)) {
        ++s.dropped_range;
        continue;
      }
      result = static_cast<float>(z_noisy);
      ++s.output_valid;
    }
  }
  if (stats != nullptr) *stats = s;
  return true;
}

}  // namespace stride::depth
