#include "hairsim/sim/scenes.h"

#include "hairsim/sim/substances.h"

namespace hairsim {

const char* Figure5VariantName(Figure5Variant v) {
  switch (v) {
    case Figure5Variant::kDry:
      return "dry";
    case Figure5Variant::kWet:
      return "wet";
    case Figure5Variant::kFixative:
      return "fixative";
  }
  return "?";
}

WindDef Figure5Wind() {
  WindDef w;
  w.direction = Vec3(1.0, 0.0, -0.4);
  w.speed = 6.0;
  w.gust_amplitude = 0.6;
  w.gust_frequency = 0.6;
  w.turbulence = 1.5;
  w.seed = 5;
  return w;
}

Status MakeFigure5Scene(Figure5Variant variant, uint64_t seed, StepWorkspace* workspace,
                        HairModel* model, HairState* state) {
  GroomDef groom;
  if (Status s = GroomPreset("figure5", seed, &groom); !s.ok()) return s;
  if (Status s = BuildModel(groom, MaterialDef{}, BodyDef{}, model); !s.ok()) return s;
  *state = MakeRestState(*model);
  state->env.wind = Figure5Wind();
  switch (variant) {
    case Figure5Variant::kDry:
      return Status::Ok();
    case Figure5Variant::kWet:
      return ApplyWater(*model, Region::All(), 1.0, state, nullptr);
    case Figure5Variant::kFixative:
      return ApplyFixative(*model, Region::All(), 1.0, 1.0, state, workspace, nullptr);
  }
  return Status::Ok();
}

}  // namespace hairsim
