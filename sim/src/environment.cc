#include "hairsim/sim/environment.h"

#include "rng.h"
#include "trig.h"

namespace hairsim {

static bool Finite(double x) {
  return std::isfinite(x);
}

Status ValidateEnvironment(const Environment& e) {
  if (!e.gravity.allFinite() || e.gravity.norm() > 100.0)
    return InvalidArgument("environment.gravity: must be finite, |g| <= 100 m/s^2");
  const WindDef& w = e.wind;
  if (!w.direction.allFinite() || w.direction.norm() < 1e-9)
    return InvalidArgument("environment.wind.direction: must be a finite non-zero vector");
  if (!Finite(w.speed) || w.speed < 0.0 || w.speed > 60.0)
    return InvalidArgument("environment.wind.speed: must be in [0, 60] m/s");
  if (!Finite(w.gust_amplitude) || w.gust_amplitude < 0.0 || w.gust_amplitude > 2.0)
    return InvalidArgument("environment.wind.gust_amplitude: must be in [0, 2]");
  if (!Finite(w.gust_frequency) || w.gust_frequency < 0.0 || w.gust_frequency > 20.0)
    return InvalidArgument("environment.wind.gust_frequency: must be in [0, 20] Hz");
  if (!Finite(w.turbulence) || w.turbulence < 0.0 || w.turbulence > 30.0)
    return InvalidArgument("environment.wind.turbulence: must be in [0, 30] m/s");
  if (!Finite(w.turbulence_scale) || w.turbulence_scale < 0.01 || w.turbulence_scale > 10.0)
    return InvalidArgument("environment.wind.turbulence_scale: must be in [0.01, 10] m");
  if (!Finite(e.humidity) || e.humidity < 0.0 || e.humidity > 1.0)
    return InvalidArgument("environment.humidity: must be in [0, 1]");
  if (!Finite(e.temperature) || e.temperature < -30.0 || e.temperature > 60.0)
    return InvalidArgument("environment.temperature: must be in [-30, 60] C");
  const DryerDef& d = e.dryer;
  if (!d.origin.allFinite()) return InvalidArgument("environment.dryer.origin: must be finite");
  if (!d.direction.allFinite() || d.direction.norm() < 1e-9)
    return InvalidArgument("environment.dryer.direction: must be a finite non-zero vector");
  if (!Finite(d.half_angle) || d.half_angle <= 0.0 || d.half_angle > 1.5)
    return InvalidArgument("environment.dryer.half_angle: must be in (0, 1.5] rad");
  if (!Finite(d.range) || d.range <= 0.0 || d.range > 5.0)
    return InvalidArgument("environment.dryer.range: must be in (0, 5] m");
  if (!Finite(d.speed) || d.speed < 0.0 || d.speed > 40.0)
    return InvalidArgument("environment.dryer.speed: must be in [0, 40] m/s");
  if (!Finite(d.temperature) || d.temperature < -30.0 || d.temperature > 150.0)
    return InvalidArgument("environment.dryer.temperature: must be in [-30, 150] C");
  return Status::Ok();
}

// Gust signal in [-1, 1]: three seeded sines at incommensurate frequencies.
static double Gust(const WindDef& w, double t) {
  Rng rng(MixSeed(w.seed, 1));
  static constexpr double kAmp[3] = {0.5, 0.3, 0.2};
  static constexpr double kFreq[3] = {1.0, 1.73, 2.91};
  double g = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double phase = rng.Uniform(0.0, 2.0 * kPi);
    g += kAmp[k] * std::sin(2.0 * kPi * w.gust_frequency * kFreq[k] * t + phase);
  }
  return g;
}

// Swirl: three seeded transverse plane waves a_k sin(k_k . p - w_k t + phi_k)
// with a_k perpendicular to k_k, so the field is divergence free.
AirField MakeAirField(const Environment& e, double t) {
  AirField f;
  const WindDef& w = e.wind;
  if (w.speed > 0.0)
    f.mean = w.direction.normalized() * (w.speed * (1.0 + w.gust_amplitude * Gust(w, t)));
  f.turbulence = w.turbulence;
  f.k = 2.0 * kPi / w.turbulence_scale;
  Rng rng(MixSeed(w.seed, 2));
  for (AirField::Wave& wave : f.waves) {
    const double z = rng.Uniform(-1.0, 1.0), az = rng.Uniform(0.0, 2.0 * kPi);
    const double rxy = std::sqrt(1.0 - z * z);
    wave.k_dir = Vec3(rxy * std::cos(az), z, rxy * std::sin(az));
    wave.amplitude = MakeFrame(wave.k_dir, Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), 1.0)).u;
    wave.omega_t = 2.0 * kPi * rng.Uniform(0.3, 1.2) * t;
    wave.phase = rng.Uniform(0.0, 2.0 * kPi);
  }
  f.dryer = e.dryer.on ? &e.dryer : nullptr;
  return f;
}

Vec3 AirField::Sample(const Vec3& p) const {
  Vec3 v;
  SampleMany(&p, 1, &v);
  return v;
}

void AirField::SampleMany(const Vec3* p, int count, Vec3* out) const {
  constexpr int kChunk = 16;  // points a pass: the swirl's arrays stay in registers and L1
  const Vec3 jet = dryer != nullptr ? Vec3(dryer->direction.normalized()) : Vec3::Zero();
  for (int begin = 0; begin < count; begin += kChunk) {
    const int n = std::min(kChunk, count - begin);
    double sx[kChunk] = {}, sy[kChunk] = {}, sz[kChunk] = {};
    if (turbulence > 0.0) {
      for (const Wave& w : waves) {
        double phase[kChunk];
        for (int i = 0; i < n; ++i) phase[i] = k * w.k_dir.dot(p[begin + i]) - w.omega_t + w.phase;
        for (int i = 0; i < n; ++i) {
          const double sn = FastSin(phase[i]);
          sx[i] += w.amplitude.x() * sn;
          sy[i] += w.amplitude.y() * sn;
          sz[i] += w.amplitude.z() * sn;
        }
      }
    }
    for (int i = 0; i < n; ++i) {
      Vec3 v = mean;
      if (turbulence > 0.0) v += turbulence * (Vec3(sx[i], sy[i], sz[i]) * (1.0 / std::sqrt(3.0)));
      if (dryer != nullptr) v += jet * (dryer->speed * DryerWeight(*dryer, p[begin + i]));
      out[begin + i] = v;
    }
  }
}

double DryerWeight(const DryerDef& d, const Vec3& p) {
  if (!d.on) return 0.0;
  const Vec3 axis = d.direction.normalized();
  const Vec3 rel = p - d.origin;
  const double along = rel.dot(axis);
  if (along <= 0.0 || along >= d.range) return 0.0;
  const double angle = FastAtan2((rel - along * axis).norm(), along);
  if (angle >= d.half_angle) return 0.0;
  const double a = 1.0 - angle / d.half_angle;  // 1 on the axis
  const double r = 1.0 - along / d.range;       // 1 at the nozzle
  return a * r;
}

}  // namespace hairsim
