// The air around the hair: gravity, wind with gusts and turbulence, humidity,
// temperature and a blow dryer. Part of the state (it changes over time).
#pragma once

#include <cstdint>

#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

struct WindDef {
  Vec3 direction = Vec3::UnitX();  // unit vector (normalised on validation)
  double speed = 0.0;              // mean speed, m/s
  double gust_amplitude = 0.0;     // gusts scale the speed by 1 + a * g(t), g in [-1, 1]
  double gust_frequency = 0.5;     // Hz
  double turbulence = 0.0;         // amplitude of the spatial swirl, m/s
  double turbulence_scale = 0.15;  // wavelength of the swirl, m
  uint64_t seed = 7;               // seeds gust phases and swirl directions
};

struct DryerDef {
  bool on = false;
  Vec3 origin = Vec3(0.0, 0.1, 0.5);      // nozzle position, m
  Vec3 direction = Vec3(0.0, 0.0, -1.0);  // jet axis (unit)
  double half_angle = 0.35;               // jet cone half angle, rad
  double range = 1.0;                     // jet reach, m
  double speed = 8.0;                     // air speed at the nozzle, m/s
  double temperature = 60.0;              // air temperature of the jet, C
};

struct Environment {
  Vec3 gravity = Vec3(0.0, -9.81, 0.0);  // m/s^2
  WindDef wind;
  double humidity = 0.5;      // relative humidity in [0, 1]
  double temperature = 20.0;  // air temperature, C
  DryerDef dryer;
};

inline Environment DefaultEnvironment() {
  return Environment{};
}

Status ValidateEnvironment(const Environment& env);

// The air at one instant: the gust factor and the swirl's seeded waves are
// worked out once, so sampling it per node costs three sines.
struct AirField {
  struct Wave {
    Vec3 k_dir, amplitude;  // unit wave vector; unit amplitude perpendicular to it
    double omega_t = 0, phase = 0;
  };
  Vec3 mean = Vec3::Zero();  // wind with its gust at this instant, m/s
  double turbulence = 0.0;   // m/s
  double k = 0.0;            // wave number of the swirl, rad/m
  Wave waves[3];
  const DryerDef* dryer = nullptr;
  Vec3 Sample(const Vec3& p) const;
  // out[i] = Sample(p[i]) for `count` points, the same bits: the swirl's
  // sines run as vector loops over the points.
  void SampleMany(const Vec3* p, int count, Vec3* out) const;
};
// The air of `env` at time t, s.
AirField MakeAirField(const Environment& env, double t);

// Weight in [0, 1] of point p inside the dryer's jet (1 on the axis near the
// nozzle, falling off with angle and distance).
double DryerWeight(const DryerDef& dryer, const Vec3& p);

}  // namespace hairsim
